#include "can/frame_log_formats.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iostream>
#include <system_error>

#include "can/asc_log.hpp"
#include "can/blf_log.hpp"
#include "can/candump_log.hpp"

namespace hilemu::can {

namespace fs = std::filesystem;

std::span<const FrameLogFormat* const> frame_log_formats() {
  static const std::array<const FrameLogFormat*, 3> formats = {&candump_frame_log_format(), &asc_frame_log_format(),
                                                               &blf_frame_log_format()};
  return formats;
}

const FrameLogFormat* find_frame_log_format(std::string_view name) {
  for (const FrameLogFormat* format : frame_log_formats()) {
    if (format->name == name) return format;
  }
  return nullptr;
}

std::string frame_log_format_names() {
  std::string names;
  for (const FrameLogFormat* format : frame_log_formats()) {
    if (!names.empty()) names += ", ";
    names += format->name;
  }
  return names;
}

namespace {

std::string lower_extension(const fs::path& name) {
  std::string extension = name.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; });
  return extension;
}

const FrameLogFormat& named_format(std::string_view format, const std::string& source) {
  if (const FrameLogFormat* found = find_frame_log_format(format)) return *found;
  throw FrameLogError(
      source, {}, "unknown frame-log format '" + std::string(format) + "' (formats: " + frame_log_format_names() + ")");
}

// Serves the sniffed head, then the rest of the source. Takes from the source only what it has
// buffered (or one character), so that reading standard input never waits for more than a line.
class PrefixedBuffer : public std::streambuf {
 public:
  PrefixedBuffer(std::string prefix, std::streambuf* source) : prefix_(std::move(prefix)), source_(source) {
    setg(prefix_.data(), prefix_.data(), prefix_.data() + prefix_.size());
  }

 protected:
  int_type underflow() override {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    std::streamsize count = 0;
    const std::streamsize available = source_->in_avail();
    if (available > 0) {
      count = source_->sgetn(chunk_.data(), std::min<std::streamsize>(available, chunk_.size()));
    } else {
      const int_type next = source_->sbumpc();
      if (traits_type::eq_int_type(next, traits_type::eof())) return traits_type::eof();
      chunk_[0] = traits_type::to_char_type(next);
      count = 1;
    }
    if (count <= 0) return traits_type::eof();
    setg(chunk_.data(), chunk_.data(), chunk_.data() + count);
    return traits_type::to_int_type(*gptr());
  }

 private:
  std::string prefix_;
  std::streambuf* source_;
  std::array<char, 65536> chunk_{};
};

class SniffedInput : public std::istream {
 public:
  SniffedInput(std::string head, std::streambuf* source, std::unique_ptr<std::filebuf> file)
      : std::istream(nullptr), file_(std::move(file)), buffer_(std::move(head), source) {
    rdbuf(&buffer_);
  }

 private:
  std::unique_ptr<std::filebuf> file_;
  PrefixedBuffer buffer_;
};

// Up to the end of the first line that is not blank, at most sniff_limit bytes.
std::string read_head(std::streambuf& source) {
  std::string head;
  bool line_has_content = false;
  while (head.size() < sniff_limit) {
    const auto next = source.sbumpc();
    if (std::streambuf::traits_type::eq_int_type(next, std::streambuf::traits_type::eof())) break;
    const char c = std::streambuf::traits_type::to_char_type(next);
    head.push_back(c);
    if (c == '\n') {
      if (line_has_content) break;
    } else if (c != ' ' && c != '\t' && c != '\r') {
      line_has_content = true;
    }
  }
  return head;
}

std::unique_ptr<FrameLogReader> open_sniffed(std::streambuf& source, std::unique_ptr<std::filebuf> file,
                                             std::string name, FrameLogReadOptions options, std::string_view format) {
  const FrameLogFormat* chosen = format.empty() ? nullptr : &named_format(format, name);
  std::string head = read_head(source);
  if (chosen == nullptr) chosen = &detect_frame_log_format(head, name);
  auto input = std::make_unique<SniffedInput>(std::move(head), &source, std::move(file));
  std::unique_ptr<FrameLogReader> reader = chosen->make_reader(*input, std::move(name), std::move(options));
  reader->own_input(std::move(input));
  reader->set_format_name(chosen->name);
  return reader;
}

const FrameLogFormat& writer_format(std::string_view format, const std::string& destination) {
  if (!format.empty()) return named_format(format, destination);
  if (const FrameLogFormat* found = find_frame_log_format_by_extension(destination)) return *found;
  throw FrameLogError(
      destination, {},
      "cannot tell the format to write from the name: give one (formats: " + frame_log_format_names() + ")");
}

std::string system_reason(int error) { return std::error_code(error, std::generic_category()).message(); }

}  // namespace

const FrameLogFormat* find_frame_log_format_by_extension(const std::filesystem::path& name) {
  const std::string extension = lower_extension(name);
  if (extension.empty()) return nullptr;
  for (const FrameLogFormat* format : frame_log_formats()) {
    if (std::find(format->extensions.begin(), format->extensions.end(), extension) != format->extensions.end()) {
      return format;
    }
  }
  return nullptr;
}

const FrameLogFormat& detect_frame_log_format(std::string_view head, const fs::path& name) {
  const FrameLogFormat* plausible = nullptr;
  for (const FrameLogFormat* format : frame_log_formats()) {
    const FrameLogMatch match = format->sniff(head);
    if (match == FrameLogMatch::certain) return *format;
    if (match == FrameLogMatch::plausible && plausible == nullptr) plausible = format;
  }
  if (const FrameLogFormat* format = find_frame_log_format_by_extension(name)) return *format;
  if (plausible != nullptr) return *plausible;
  throw FrameLogError(name.string(), {},
                      "not a frame log this build reads, by its content nor by its extension (formats: " +
                          frame_log_format_names() + ")");
}

std::unique_ptr<FrameLogReader> open_frame_log_reader(std::istream& input, std::string source,
                                                      FrameLogReadOptions options, std::string_view format) {
  if (input.rdbuf() == nullptr) throw FrameLogError(source, {}, "no input stream");
  return open_sniffed(*input.rdbuf(), nullptr, std::move(source), std::move(options), format);
}

std::unique_ptr<FrameLogReader> open_frame_log_reader(const fs::path& path, FrameLogReadOptions options,
                                                      std::string_view format) {
  if (path == "-") return open_frame_log_reader(std::cin, "<stdin>", std::move(options), format);
  std::error_code status_error;
  if (fs::is_directory(path, status_error)) throw FrameLogError(path.string(), {}, "is a directory, not a log file");
  auto file = std::make_unique<std::filebuf>();
  errno = 0;
  if (file->open(path, std::ios::in | std::ios::binary) == nullptr) {
    const int error = errno;
    throw FrameLogError(path.string(), {},
                        "cannot open: " + (error != 0 ? system_reason(error) : std::string("unknown reason")));
  }
  std::streambuf& source = *file;
  return open_sniffed(source, std::move(file), path.string(), std::move(options), format);
}

std::unique_ptr<FrameLogWriter> open_frame_log_writer(std::ostream& output, std::string destination,
                                                      std::string_view format, FrameLogWriteOptions options) {
  return writer_format(format, destination).make_writer(output, std::move(destination), std::move(options));
}

std::unique_ptr<FrameLogWriter> open_frame_log_writer(const fs::path& path, std::string_view format,
                                                      FrameLogWriteOptions options) {
  if (path == "-") return open_frame_log_writer(std::cout, "<stdout>", format, std::move(options));
  const FrameLogFormat& chosen = writer_format(format, path.string());
  auto file = std::make_unique<std::ofstream>();
  errno = 0;
  file->open(path, std::ios::out | std::ios::binary | std::ios::trunc);
  if (!*file) {
    const int error = errno;
    throw FrameLogError(path.string(), {},
                        "cannot create: " + (error != 0 ? system_reason(error) : std::string("unknown reason")));
  }
  std::unique_ptr<FrameLogWriter> writer = chosen.make_writer(*file, path.string(), std::move(options));
  writer->own_output(std::move(file));
  return writer;
}

}  // namespace hilemu::can
