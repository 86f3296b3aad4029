// `hilemu log convert IN OUT` and `hilemu log info FILE`: any frame-log format of the registry
// (can/frame_log_formats.hpp) to any, and what a log holds. Thin: the formats do the work.

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "can/frame_log_formats.hpp"
#include "common/error.hpp"
#include "common/replacing_file.hpp"
#include "hil/replay/replay_input.hpp"
#include "tools/hilemu/commands.hpp"

namespace hilemu::hil {

namespace {

namespace fs = std::filesystem;

struct LogOptions {
  std::string input;
  std::string output;
  std::string input_format;
  std::string output_format;
  std::vector<std::string> channels;  // FROM=TO
  bool lenient = false;
};

constexpr std::size_t max_listed_skips = 20;
constexpr std::size_t max_listed_ids = 100'000;  // distinct (channel, id) pairs `log info` tells apart

std::map<std::string, std::string> channel_renames(const std::vector<std::string>& pairs) {
  std::map<std::string, std::string> renames;
  for (const std::string& pair : pairs) {
    const std::size_t equals = pair.find('=');
    if (equals == 0 || equals == std::string::npos || equals + 1 == pair.size()) {
      throw UsageError("--channel " + pair + ": expected FROM=TO, e.g. 1=vcan0 (the log's channel, the new name)");
    }
    if (!renames.emplace(pair.substr(0, equals), pair.substr(equals + 1)).second) {
      throw UsageError("--channel " + pair + ": channel '" + pair.substr(0, equals) + "' is renamed twice");
    }
  }
  return renames;
}

std::unique_ptr<can::FrameLogReader> open_input(const LogOptions& options) {
  can::FrameLogReadOptions read_options;
  read_options.lenient = options.lenient;
  return can::open_frame_log_reader(options.input, std::move(read_options), options.input_format);
}

void report_skip(const can::FrameLogReader& reader, const can::FrameLogRecord& record) {
  if (reader.statistics().skipped > max_listed_skips) return;
  std::cerr << can::format_location(reader.source(), record.location) << ": warning: skipped: " << record.problem
            << '\n';
}

std::string seconds_text(std::int64_t nanoseconds) {
  const bool negative = nanoseconds < 0;
  const auto magnitude =
      negative ? 0 - static_cast<std::uint64_t>(nanoseconds) : static_cast<std::uint64_t>(nanoseconds);
  return fmt::format("{}{}.{:09}", negative ? "-" : "", magnitude / 1'000'000'000U, magnitude % 1'000'000'000U);
}

std::string totals_text(const can::FrameLogStatistics& statistics) {
  return fmt::format("{} frames ({} error frames), {} other records, {} skipped", statistics.frames,
                     statistics.error_frames, statistics.other, statistics.skipped);
}

int run_convert(const LogOptions& options) {
  const std::map<std::string, std::string> renames = channel_renames(options.channels);
  std::error_code same_error;
  if (options.output != "-" && fs::exists(options.output) &&
      fs::equivalent(options.input, options.output, same_error)) {
    throw UsageError(options.output + ": is the input file too: converting would overwrite what it reads");
  }
  const auto reader = open_input(options);
  // A file is replaced only by a whole conversion: one that stops at a bad record leaves none behind.
  std::optional<ReplacingFile> file;
  if (options.output != "-") file.emplace(options.output);
  // Standard output has no extension to tell the format by: candump text, what a shell pipes on.
  const std::string format = options.output == "-" && options.output_format.empty() ? "candump" : options.output_format;
  const auto writer = file ? can::open_frame_log_writer(file->stream(), options.output, format)
                           : can::open_frame_log_writer(options.output, format);
  can::FrameLogRecord record;
  while (reader->next(record)) {
    if (record.kind == can::FrameLogRecordKind::skipped) report_skip(*reader, record);
    if (record.kind != can::FrameLogRecordKind::frame) continue;
    if (const auto renamed = renames.find(record.entry.channel_name); renamed != renames.end()) {
      record.entry.channel_name = renamed->second;
    }
    writer->write(record.entry);
  }
  writer->close();
  if (file) file->commit();
  std::cerr << "hilemu log convert: " << options.input << " -> " << options.output << ": " << writer->entries_written()
            << " frames written; read " << totals_text(reader->statistics()) << '\n';
  return 0;
}

std::string format_name(const std::string& path, const std::string& named) {
  if (!named.empty()) return named;
  if (path == "-") return "?";
  std::ifstream file(path, std::ios::binary);
  std::string head(can::sniff_limit, '\0');
  file.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(file.gcount()));
  return std::string(can::detect_frame_log_format(head, path).name);
}

int run_info(const LogOptions& options) {
  const auto reader = open_input(options);
  // Per channel: frames, error frames; per channel and id: frames.
  std::map<std::string, std::pair<std::uint64_t, std::uint64_t>> channels;
  std::map<std::tuple<std::string, bool, std::uint32_t>, std::uint64_t> ids;
  std::uint64_t ids_not_listed = 0;
  std::optional<std::int64_t> first;
  std::int64_t earliest = 0;
  std::int64_t latest = 0;
  std::uint64_t backwards = 0;
  std::int64_t furthest_back = 0;  // ns, the most a frame is earlier than a frame before it
  can::FrameLogRecord record;
  while (reader->next(record)) {
    if (record.kind == can::FrameLogRecordKind::skipped) report_skip(*reader, record);
    if (record.kind != can::FrameLogRecordKind::frame) continue;
    const can::TimedFrame& timed = record.entry.timed_frame;
    auto& channel = channels[record.entry.channel_name];
    if (timed.error_frame) {
      ++channel.second;
    } else {
      ++channel.first;
      const auto key = std::make_tuple(record.entry.channel_name, timed.frame.extended, timed.frame.id);
      if (const auto found = ids.find(key); found != ids.end()) {
        ++found->second;
      } else if (ids.size() < max_listed_ids) {
        ids.emplace(key, 1);
      } else {
        ++ids_not_listed;
      }
    }
    if (record.entry.time_known) {
      const std::int64_t time = timed.time.count();
      // As replay counts (and orders): a frame earlier than the latest one before it.
      if (!first) {
        first = earliest = latest = time;
      } else if (time < latest) {
        ++backwards;
        furthest_back = std::max(furthest_back, latest - time);
      }
      earliest = std::min(earliest, time);
      latest = std::max(latest, time);
    }
  }
  fmt::print("file: {} ({})\n", options.input, format_name(options.input, options.input_format));
  fmt::print("records: {}: {}\n", reader->statistics().records, totals_text(reader->statistics()));
  if (first) {
    fmt::print("time: {} .. {} ({} s)\n", seconds_text(earliest), seconds_text(latest),
               seconds_text(latest - earliest));
    if (backwards > 0) {
      fmt::print(
          "time goes backwards: {} frames earlier than one before them, by at most {} s (hilemu replay puts "
          "frames back in time order within --reorder-window, default {:g} s)\n",
          backwards, seconds_text(furthest_back), std::chrono::duration<double>(hil::default_reorder_window).count());
    }
  } else {
    fmt::print("time: none (no frame has a time stamp)\n");
  }
  for (const auto& [name, counts] : channels) {
    fmt::print("channel {}: {} frames, {} error frames\n", name, counts.first, counts.second);
    for (const auto& [key, count] : ids) {
      const auto& [channel, extended, id] = key;
      if (channel != name) continue;
      fmt::print("  {}  {}\n", extended ? fmt::format("{:08X}", id) : fmt::format("{:03X}", id), count);
    }
  }
  if (ids_not_listed > 0) fmt::print("frames of ids not listed (over {} ids): {}\n", max_listed_ids, ids_not_listed);
  return 0;
}

}  // namespace

void add_log_command(CLI::App& app) {
  auto options = std::make_shared<LogOptions>();
  auto* log = app.add_subcommand(
      "log", "Convert frame logs between formats (" + can::frame_log_format_names() + ") and tell what one holds");
  log->require_subcommand(1);
  const auto input_options = [&](CLI::App* command) {
    command->add_option(
        "--input-format", options->input_format,
        "Format of the input (default: by content, then extension; " + can::frame_log_format_names() + ")");
    command->add_flag("--lenient", options->lenient,
                      "Skip bad records (counted, the first ones listed) instead of stopping");
  };

  auto* convert = log->add_subcommand("convert", "Convert IN to OUT (format by OUT's extension, or --format)");
  convert->add_option("IN", options->input, "Input log ('-': standard input)")->required();
  convert->add_option("OUT", options->output, "Output log ('-': standard output, candump text unless --format)")
      ->required();
  convert->add_option("--format", options->output_format, "Format of OUT (" + can::frame_log_format_names() + ")");
  convert->add_option("--channel", options->channels, "Rename a channel: FROM=TO (e.g. 1=vcan0), repeatable");
  input_options(convert);
  convert->callback([options] { command_exit_status() = run_convert(*options); });

  auto* info = log->add_subcommand("info", "Time span, frames per channel and id, error frames of a log");
  info->add_option("FILE", options->input, "Log file ('-': standard input)")->required();
  input_options(info);
  info->callback([options] { command_exit_status() = run_info(*options); });
}

}  // namespace hilemu::hil
