#include "common/replacing_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <system_error>

#include "common/error.hpp"

namespace hilemu {

namespace fs = std::filesystem;

namespace {

std::string reason_of(int error) { return error != 0 ? std::strerror(error) : "unknown reason"; }

}  // namespace

ReplacingFile::ReplacingFile(fs::path path) : path_(std::move(path)), target_(path_) {
  std::error_code error;
  const fs::file_status status = fs::status(path_, error);  // follows links
  const bool exists = !error && fs::exists(status);
  if (exists && !fs::is_regular_file(status)) {
    // A device, FIFO or socket (or a directory, which the open refuses): written as it is.
    errno = 0;
    stream_.open(path_, std::ios::out | std::ios::binary);
    if (!stream_) {
      throw Error(path_.string() + ": error: cannot open for writing: " + reason_of(errno));
    }
    return;
  }
  if (exists) {
    target_ = fs::canonical(path_, error);
    if (error) target_ = path_;
    permissions_ = status.permissions();
  } else if (fs::is_symlink(fs::symlink_status(path_, error))) {
    // A link to nothing yet: written through, as any program writing to it would.
    errno = 0;
    stream_.open(path_, std::ios::out | std::ios::binary | std::ios::trunc);
    if (!stream_) throw Error(path_.string() + ": error: cannot open for writing: " + reason_of(errno));
    return;
  }
  temporary_ = target_.string() + ".partial-" + std::to_string(::getpid());
  errno = 0;
  stream_.open(temporary_, std::ios::out | std::ios::binary | std::ios::trunc);
  if (!stream_) {
    const int open_error = errno;
    throw Error(path_.string() + ": error: cannot create " + temporary_.filename().string() +
                " beside it: " + reason_of(open_error));
  }
}

ReplacingFile::~ReplacingFile() {
  if (committed_ || temporary_.empty()) return;
  stream_.close();
  std::error_code ignored;
  fs::remove(temporary_, ignored);
}

void ReplacingFile::commit() {
  stream_.flush();
  const bool written = static_cast<bool>(stream_);
  stream_.close();
  if (!written || stream_.fail()) {
    throw Error(path_.string() +
                (temporary_.empty()
                     ? std::string(": error: cannot write")
                     : std::string(": error: cannot write the file (disk full?); it is left as it was")));
  }
  if (!temporary_.empty()) {
    std::error_code error;
    if (permissions_) fs::permissions(temporary_, *permissions_, fs::perm_options::replace, error);
    fs::rename(temporary_, target_, error);
    if (error) {
      throw Error(path_.string() + ": error: cannot replace the file: " + error.message() + "; it is left as it was");
    }
  }
  committed_ = true;
}

}  // namespace hilemu
