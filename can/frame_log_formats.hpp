#pragma once
// The frame-log formats this build reads and writes, by name ("candump", "asc", "blf"), and the
// choice of a format for an input: by content first (each format sniffs the first bytes), then by
// the file's extension. A new format adds its FrameLogFormat to the list in frame_log_formats.cpp.
//
// Choice, in order: a format whose sniff is `certain` (a signature, a line only it writes); else the
// format of the extension (.log, .asc, .blf); else a format whose sniff finds its content
// `plausible` (candump: any text); else a FrameLogError naming the formats. The sniffed bytes are
// read once and then handed to the reader, so standard input works and streams (the head ends at
// the first line that is not blank, at most sniff_limit bytes).

#include <filesystem>
#include <istream>
#include <memory>
#include <ostream>
#include <span>
#include <string>
#include <string_view>

#include "can/frame_log.hpp"

namespace hilemu::can {

enum class FrameLogMatch : std::uint8_t { no, plausible, certain };

struct FrameLogFormat {
  std::string_view name;  // as given to --format
  std::string_view description;
  std::span<const std::string_view> extensions;  // with the dot, lower case
  FrameLogMatch (*sniff)(std::string_view head);
  std::unique_ptr<FrameLogReader> (*make_reader)(std::istream& input, std::string source, FrameLogReadOptions);
  std::unique_ptr<FrameLogWriter> (*make_writer)(std::ostream& output, std::string destination, FrameLogWriteOptions);
};

constexpr std::size_t sniff_limit = 4096;

// A format's registration from its reader and writer classes, each constructed from the stream, the
// name and the options (what every format's make_reader and make_writer did by hand).
template <class Reader, class Writer>
FrameLogFormat make_frame_log_format(std::string_view name, std::string_view description,
                                     std::span<const std::string_view> extensions,
                                     FrameLogMatch (*sniff)(std::string_view head)) {
  return FrameLogFormat{
      .name = name,
      .description = description,
      .extensions = extensions,
      .sniff = sniff,
      .make_reader = [](std::istream& input, std::string source,
                        FrameLogReadOptions options) -> std::unique_ptr<FrameLogReader> {
        return std::make_unique<Reader>(input, std::move(source), std::move(options));
      },
      .make_writer = [](std::ostream& output, std::string destination,
                        FrameLogWriteOptions options) -> std::unique_ptr<FrameLogWriter> {
        return std::make_unique<Writer>(output, std::move(destination), std::move(options));
      },
  };
}

std::span<const FrameLogFormat* const> frame_log_formats();
const FrameLogFormat* find_frame_log_format(std::string_view name);
// The format whose extension `name` has (case-insensitive), or nullptr.
const FrameLogFormat* find_frame_log_format_by_extension(const std::filesystem::path& name);
std::string frame_log_format_names();  // "candump" / "candump, asc, blf"

// The format of an input whose first bytes are `head` (see above); `name` gives the extension.
// Throws FrameLogError naming `name` and the formats.
const FrameLogFormat& detect_frame_log_format(std::string_view head, const std::filesystem::path& name);

// A reader of `input`, its format chosen (empty `format`) or named. `source` names it in messages and
// gives the extension. The input must outlive the reader.
std::unique_ptr<FrameLogReader> open_frame_log_reader(std::istream& input, std::string source,
                                                      FrameLogReadOptions options = {}, std::string_view format = {});
// A reader of the file `path` ("-": standard input); throws FrameLogError when it cannot be opened.
std::unique_ptr<FrameLogReader> open_frame_log_reader(const std::filesystem::path& path,
                                                      FrameLogReadOptions options = {}, std::string_view format = {});

// A writer to `output` in the named format, or (empty) the format of `destination`'s extension.
std::unique_ptr<FrameLogWriter> open_frame_log_writer(std::ostream& output, std::string destination,
                                                      std::string_view format = {}, FrameLogWriteOptions options = {});
// A writer to the file `path` ("-": standard output), created or truncated.
std::unique_ptr<FrameLogWriter> open_frame_log_writer(const std::filesystem::path& path, std::string_view format = {},
                                                      FrameLogWriteOptions options = {});

}  // namespace hilemu::can
