#include "hil/replay/sha256.hpp"

#include <array>
#include <fstream>
#include <memory>

#include <openssl/evp.h>

namespace hilemu::hil {
namespace {

struct DigestContextDeleter {
  void operator()(EVP_MD_CTX* context) const noexcept { EVP_MD_CTX_free(context); }
};
using DigestContext = std::unique_ptr<EVP_MD_CTX, DigestContextDeleter>;

DigestContext start_digest() {
  DigestContext context(EVP_MD_CTX_new());
  if (!context || EVP_DigestInit_ex(context.get(), EVP_sha256(), nullptr) != 1) {
    throw HashError("OpenSSL: cannot start a SHA-256 digest");
  }
  return context;
}

std::string finish_digest(EVP_MD_CTX* context) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int length = 0;
  if (EVP_DigestFinal_ex(context, digest.data(), &length) != 1) throw HashError("OpenSSL: SHA-256 digest failed");
  static constexpr char digits[] = "0123456789abcdef";
  std::string text;
  text.reserve(2 * length);
  for (unsigned int index = 0; index < length; ++index) {
    text.push_back(digits[digest[index] >> 4]);
    text.push_back(digits[digest[index] & 0xF]);
  }
  return text;
}

}  // namespace

std::string sha256_hex(std::string_view bytes) {
  DigestContext context = start_digest();
  if (EVP_DigestUpdate(context.get(), bytes.data(), bytes.size()) != 1)
    throw HashError("OpenSSL: SHA-256 digest failed");
  return finish_digest(context.get());
}

std::string sha256_file(const std::filesystem::path& file) {
  std::ifstream input(file, std::ios::binary);
  if (!input) throw HashError(file.string() + ": cannot read the file to hash it");
  DigestContext context = start_digest();
  std::array<char, 1 << 16> buffer{};
  while (input) {
    input.read(buffer.data(), buffer.size());
    const std::streamsize got = input.gcount();
    if (got > 0 && EVP_DigestUpdate(context.get(), buffer.data(), static_cast<std::size_t>(got)) != 1) {
      throw HashError("OpenSSL: SHA-256 digest failed");
    }
  }
  if (input.bad()) throw HashError(file.string() + ": read error while hashing");
  return finish_digest(context.get());
}

}  // namespace hilemu::hil
