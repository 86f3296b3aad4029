#pragma once
// Shared by the ASC and BLF tests: a file's bytes, and a log converted through the frame-log seam.

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "can/frame_log_formats.hpp"

namespace hilemu::can::testing {

inline std::string file_bytes(const std::filesystem::path& path) {
  std::ifstream input(path, std::ios::binary);
  std::ostringstream text;
  text << input.rdbuf();
  return std::move(text).str();
}

inline std::string source_file(const std::string& relative) {
  return file_bytes(std::filesystem::path(HILEMU_SOURCE_DIR) / relative);
}

// Every frame of `bytes` (format by content) written in `format`.
inline std::string convert(const std::string& bytes, std::string_view format, FrameLogReadOptions options = {}) {
  std::istringstream input(bytes);
  const auto reader = open_frame_log_reader(input, "in", std::move(options));
  std::ostringstream output;
  const auto writer = open_frame_log_writer(output, "out", format);
  FrameLogRecord record;
  while (reader->next_frame(record)) writer->write(record.entry);
  writer->close();
  return std::move(output).str();
}

// What reading `bytes` to the end throws ("no error" when nothing).
inline std::string read_error(const std::string& bytes, FrameLogReadOptions options = {},
                              std::string_view format = {}) {
  std::istringstream input(bytes);
  try {
    const auto reader = open_frame_log_reader(input, "test", std::move(options), format);
    FrameLogRecord record;
    while (reader->next(record)) {
    }
  } catch (const FrameLogError& error) {
    return error.what();
  }
  return "no error";
}

}  // namespace hilemu::can::testing
