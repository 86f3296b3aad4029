#include "common/replacing_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <system_error>

#include "common/error.hpp"

namespace hilemu {

ReplacingFile::ReplacingFile(std::filesystem::path path)
    : path_(std::move(path)), temporary_(path_.string() + ".partial-" + std::to_string(::getpid())) {
  errno = 0;
  stream_.open(temporary_, std::ios::out | std::ios::binary | std::ios::trunc);
  if (!stream_) {
    const int error = errno;
    throw Error(path_.string() + ": error: cannot create " + temporary_.filename().string() +
                " beside it: " + (error != 0 ? std::strerror(error) : "unknown reason"));
  }
}

ReplacingFile::~ReplacingFile() {
  if (committed_) return;
  stream_.close();
  std::error_code ignored;
  std::filesystem::remove(temporary_, ignored);
}

void ReplacingFile::commit() {
  stream_.flush();
  const bool written = static_cast<bool>(stream_);
  stream_.close();
  if (!written || stream_.fail()) {
    throw Error(path_.string() + ": error: cannot write the file (disk full?); it is left as it was");
  }
  std::error_code error;
  std::filesystem::rename(temporary_, path_, error);
  if (error) {
    throw Error(path_.string() + ": error: cannot replace the file: " + error.message() + "; it is left as it was");
  }
  committed_ = true;
}

}  // namespace hilemu
