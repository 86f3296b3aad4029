#pragma once
// A file written whole or not at all. A command that fails half-way (a bad record in its input, a
// replay whose input changed) must not leave half a file that looks whole: a BLF with a valid header
// and no frames, an ASC cut off between two lines. The bytes go to a temporary file beside the file
// (the same directory, so that the rename is atomic); commit() renames it over the file, and without
// commit() (an error, an exception) it is removed and the file is as it was.
//
// Only a regular file (or a path where there is none yet) is replaced so. A device or a FIFO
// (/dev/null, a pipe to another tool), any path under /dev or /proc, and the file standard output or
// error goes to (/dev/stdout after `> out.log`, by whatever name) are written directly: renaming over
// them would put a regular file in the place of /dev/null (as root), or cut a redirected output short.
// A socket cannot be opened and is an error. A symbolic link is followed: its target is replaced (or
// created whole), the link stays, and a replaced file keeps its permission bits (not set-user-id).

#include <filesystem>
#include <fstream>
#include <optional>
#include <ostream>

namespace hilemu {

class ReplacingFile {
 public:
  explicit ReplacingFile(std::filesystem::path path);  // throws Error when the output cannot be created
  ReplacingFile(const ReplacingFile&) = delete;
  ReplacingFile& operator=(const ReplacingFile&) = delete;
  ~ReplacingFile();

  std::ostream& stream() noexcept { return *output_; }
  // The temporary file; empty when the path is written directly (not a regular file).
  const std::filesystem::path& temporary() const noexcept { return temporary_; }
  // Flushes, closes and renames over the file; throws Error when any of it fails (nothing replaced).
  void commit();

 private:
  std::filesystem::path path_;    // as given, for messages
  std::filesystem::path target_;  // the file replaced: the path, or the regular file a link leads to
  std::filesystem::path temporary_;
  std::optional<std::filesystem::perms> permissions_;  // of the file replaced
  std::ofstream stream_;
  std::ostream* output_ = &stream_;  // stream_, or the standard stream whose file the path is
  bool committed_ = false;
};

}  // namespace hilemu
