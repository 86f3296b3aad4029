#include "common/replacing_file.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iostream>
#include <optional>
#include <utility>
#include <string>
#include <system_error>

#include "common/error.hpp"

namespace hilemu {

namespace fs = std::filesystem;

namespace {

std::string reason_of(int error) { return error != 0 ? std::strerror(error) : "unknown reason"; }

// The standard stream whose file `path` is (/dev/stdout, /proc/self/fd/1, or the file a shell
// redirected it to, by any name), or nullptr. Such a file is written through the stream itself, which
// shares its offset with the shell and the commands before and after: reopened by name, the output
// would overwrite what they wrote (or, renamed over, cut it off).
std::ostream* standard_stream_of(const fs::path& path) {
  struct stat named {};
  if (::stat(path.c_str(), &named) != 0) return nullptr;
  for (const auto& [descriptor, stream] : {std::pair<int, std::ostream*>{STDOUT_FILENO, &std::cout},
                                           std::pair<int, std::ostream*>{STDERR_FILENO, &std::cerr}}) {
    struct stat open {};
    if (::fstat(descriptor, &open) == 0 && open.st_dev == named.st_dev && open.st_ino == named.st_ino) return stream;
  }
  return nullptr;
}

// The path a chain of symbolic links ends at (the file itself when it is none), or nullopt for a loop.
std::optional<fs::path> link_target(fs::path path) {
  for (int depth = 0; depth < 40; ++depth) {
    std::error_code error;
    if (!fs::is_symlink(fs::symlink_status(path, error))) return path;
    const fs::path next = fs::read_symlink(path, error);
    if (error) return std::nullopt;
    path = next.is_absolute() ? next : path.parent_path() / next;
  }
  return std::nullopt;
}

}  // namespace

ReplacingFile::ReplacingFile(fs::path path) : path_(std::move(path)), target_(path_) {
  std::error_code error;
  const fs::file_status status = fs::status(path_, error);  // follows links
  const bool exists = !error && fs::exists(status);
  const std::string text = path_.lexically_normal().string();
  const bool special_path = text.starts_with("/dev/") || text.starts_with("/proc/");
  if (std::ostream* standard = exists ? standard_stream_of(path_) : nullptr) {
    output_ = standard;
    return;
  }
  if ((exists && !fs::is_regular_file(status)) || special_path) {
    // A device or FIFO, or a path under /dev or /proc: written as it is (a socket or a directory is
    // refused by the open).
    errno = 0;
    stream_.open(path_, std::ios::out | std::ios::binary | std::ios::trunc);
    if (!stream_) {
      throw Error(path_.string() + ": error: cannot open for writing: " + reason_of(errno));
    }
    return;
  }
  // A link (to a file, or to none yet) stays a link: its target is replaced, or created whole.
  if (const std::optional<fs::path> target = link_target(path_)) target_ = *target;
  if (exists) {
    // Not the owner's set-user-id and set-group-id bits on a file the runner now owns.
    permissions_ = status.permissions() & fs::perms::all;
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
  output_->flush();
  bool written = static_cast<bool>(*output_);
  if (output_ == &stream_) {
    stream_.close();
    written = written && !stream_.fail();
  }
  if (!written) {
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
