#pragma once
// SHA-256 of files and text (OpenSSL's EVP interface), as lower-case hex. Recordings pin the DBC,
// mapping and vehicle preset they were made with by these digests, and the replay tests pin the
// digest of an output log.

#include <filesystem>
#include <string>
#include <string_view>

#include "common/error.hpp"

namespace hilemu::hil {

// A file that cannot be read to hash it: exit status 2.
class HashError : public Error {
 public:
  using Error::Error;
};

std::string sha256_hex(std::string_view bytes);
// Throws HashError naming the file when it cannot be read.
std::string sha256_file(const std::filesystem::path& file);

}  // namespace hilemu::hil
