#pragma once
// SHA-256 of files and text (OpenSSL's EVP interface), as lower-case hex. Recordings pin the DBC,
// mapping and vehicle preset they were made with by these digests, and the replay tests pin the
// digest of an output log.

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace hilemu::hil {

class HashError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::string sha256_hex(std::string_view bytes);
// Throws HashError naming the file when it cannot be read.
std::string sha256_file(const std::filesystem::path& file);

}  // namespace hilemu::hil
