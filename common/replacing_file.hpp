#pragma once
// A file written whole or not at all. A command that fails half-way (a bad record in its input, a
// replay whose input changed) must not leave half a file that looks whole: a BLF with a valid header
// and no frames, an ASC cut off between two lines. The bytes go to a temporary file beside the path
// (the same directory, so that the rename is atomic); commit() renames it over the path, and without
// commit() (an error, an exception) it is removed and the path is as it was.

#include <filesystem>
#include <fstream>
#include <ostream>

namespace hilemu {

class ReplacingFile {
 public:
  explicit ReplacingFile(std::filesystem::path path);  // throws Error when the temporary cannot be created
  ReplacingFile(const ReplacingFile&) = delete;
  ReplacingFile& operator=(const ReplacingFile&) = delete;
  ~ReplacingFile();

  std::ostream& stream() noexcept { return stream_; }
  const std::filesystem::path& temporary() const noexcept { return temporary_; }
  // Flushes, closes and renames over the path; throws Error when any of it fails (nothing replaced).
  void commit();

 private:
  std::filesystem::path path_;
  std::filesystem::path temporary_;
  std::ofstream stream_;
  bool committed_ = false;
};

}  // namespace hilemu
