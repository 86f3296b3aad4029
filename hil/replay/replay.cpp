#include "hil/replay/replay.hpp"

#include <charconv>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "can/frame_log_formats.hpp"
#include "can/text_line_reader.hpp"
#include "hil/replay/tick_walk.hpp"

namespace hilemu::hil {

ReplayRun run_replay(Session& session, const ReplayInput& input) {
  // No reserve from last_tick: the simulated span is not the input's size (ReplayReadOptions::max_ticks).
  std::vector<OutputRecord> outputs;
  ReplayRun run = run_replay(session, input, [&outputs](const OutputRecord& output) { outputs.push_back(output); });
  run.outputs = std::move(outputs);
  return run;
}

ReplayRun run_replay(Session& session, const ReplayInput& input, const OutputSink& sink) {
  return run_replay(session, input, sink, nullptr);
}

ReplayRun run_replay(Session& session, const ReplayInput& input, const OutputSink& sink, ControlLog* commands) {
  ReplayRun run;
  TickWalk walk(input);
  while (const std::optional<TickWalk::Step> step = walk.next()) {
    const std::uint64_t tick = step->tick;
    if (step->entry != nullptr && step->entry->timing) session.set_timing(*step->entry->timing);
    while (commands != nullptr && commands->peek() != nullptr && commands->peek()->tick <= tick) {
      const ReplayCommand taken = commands->take();
      control::Command& command = *taken.command;
      control::apply_command(session, command, tick);
      if (!command.ok) {
        if (run.command_failures.size() < max_listed_replay_notes) {
          run.command_failures.push_back(fmt::format("{}:{}: {} refused at tick {}: {}", recording_control_file,
                                                     taken.line, control::to_string(command.kind), tick,
                                                     command.error));
        }
        continue;
      }
      ++run.commands_applied;
      if (command.kind == control::CommandKind::marker) {
        ++run.marker_count;
        if (run.markers.size() < max_listed_replay_notes) {
          run.markers.push_back(fmt::format("tick {}: {}", tick, command.text));
        }
      }
    }
    for (const can::TimedFrame& sent : session.tick(tick, step->frames)) {
      sink({tick, sent.frame, sent.channel, false, 0, sent.error_frame});
      ++run.frames_sent;
    }
    ++run.ticks_run;
  }
  if (input.finish) {
    const std::uint64_t last = session.last_tick().value_or(0);
    for (const can::TimedFrame& sent : session.finish()) {
      sink({last, sent.frame, sent.channel, true, 0, sent.error_frame});
      ++run.frames_sent;
    }
  }
  return run;
}

void write_output_record(can::FrameLogWriter& writer, const OutputRecord& output, const can::CandumpTimestamp& start,
                         std::int64_t step_ns, std::span<const std::string> interfaces) {
  can::FrameLogEntry entry;
  entry.time_known = true;
  entry.timed_frame.direction = can::Direction::unknown;  // candump -l as canplayer reads it: no R/T
  entry.timed_frame.frame = output.frame;
  entry.timed_frame.error_frame = output.error_frame;
  entry.timed_frame.channel = output.channel;
  entry.timed_frame.time = std::chrono::nanoseconds(to_nanoseconds(tick_timestamp(start, step_ns, output.tick)));
  entry.channel_name =
      interfaces.empty() ? std::string() : interfaces[std::min<std::size_t>(output.channel, interfaces.size() - 1)];
  writer.write(entry);
}

void write_output_log(can::FrameLogWriter& writer, const std::vector<OutputRecord>& outputs,
                      const can::CandumpTimestamp& start, std::int64_t step_ns,
                      std::span<const std::string> interfaces) {
  for (const OutputRecord& output : outputs) write_output_record(writer, output, start, step_ns, interfaces);
}

std::string format_output_log(const std::vector<OutputRecord>& outputs, const can::CandumpTimestamp& start,
                              std::int64_t step_ns, std::span<const std::string> interfaces) {
  std::ostringstream text;
  const auto writer = can::open_frame_log_writer(text, "output log", "candump");
  write_output_log(*writer, outputs, start, step_ns, interfaces);
  writer->close();
  return std::move(text).str();
}

OutputLogReader::OutputLogReader(const std::filesystem::path& file, const can::CandumpTimestamp& start,
                                 std::int64_t step_ns, std::uint64_t final_frames,
                                 std::span<const std::string> interfaces, bool lenient, SkippedLines& skipped)
    : path_(file.string()),
      start_(start),
      step_ns_(step_ns),
      final_frames_(final_frames),
      interfaces_(interfaces),
      lenient_(lenient),
      skipped_(skipped) {
  if (!std::filesystem::exists(file)) throw ReplayError(path_ + ": error: no such file");
  can::FrameLogReadOptions options;
  options.lenient = true;  // every bad line comes back as a record; read_one decides
  try {
    reader_ = can::open_frame_log_reader(file, std::move(options), recording_log_format_of(file));
  } catch (const can::FrameLogError& error) {
    throw ReplayError(error.what());
  }
}

OutputLogReader::~OutputLogReader() = default;

bool OutputLogReader::read_one() {
  const auto report = [this](std::string message) {
    if (!lenient_) throw ReplayError(message);
    skipped_.add(std::move(message));
  };
  try {
    can::FrameLogRecord record;
    while (reader_->next(record)) {
      if (record.kind == can::FrameLogRecordKind::skipped) {
        report(fmt::format("{}: error: {}", can::format_location(path_, record.location), record.problem));
        continue;
      }
      if (record.kind != can::FrameLogRecordKind::frame) continue;
      const can::FrameLogEntry& entry = record.entry;
      const std::optional<std::uint64_t> tick =
          entry.time_known ? tick_of_timestamp(start_, step_ns_, from_nanoseconds(entry.timed_frame.time.count()))
                           : std::nullopt;
      // A text log's line (the stamp is column 1), a binary log's byte offset.
      const std::string at = record.location.line != 0 ? fmt::format("{}:{}", path_, record.location.line)
                                                       : can::format_location(path_, record.location);
      if (!tick) {
        report(fmt::format("{}{}: error: the timestamp is not a simulated time of this recording (before its START)",
                           at, record.location.line != 0 ? ":1" : ""));
        continue;
      }
      const std::optional<can::Channel> channel = channel_of_interface(interfaces_, entry.channel_name);
      if (!channel) {
        report(fmt::format("{}: error: interface '{}' is none of the recording's buses ({})", at, entry.channel_name,
                           fmt::join(interfaces_, ", ")));
        continue;
      }
      lookahead_.push_back(
          {*tick, entry.timed_frame.frame, *channel, false, record.location.line, entry.timed_frame.error_frame});
      // candump writes an error frame's classes as 8 digits, read back as a 29-bit id: the session
      // sends it (and the kernel reports it) without the extended flag.
      if (entry.timed_frame.error_frame) lookahead_.back().frame.extended = false;
      return true;
    }
  } catch (const can::FrameLogError& error) {
    throw ReplayError(error.what());
  }
  return false;
}

std::optional<OutputRecord> OutputLogReader::next() {
  // A record is known not to be one of the last final_frames once final_frames more follow it.
  while (!at_end_ && lookahead_.size() <= final_frames_) {
    if (!read_one()) at_end_ = true;
  }
  if (lookahead_.empty()) return std::nullopt;
  OutputRecord record = lookahead_.front();
  lookahead_.pop_front();
  record.final = at_end_ && lookahead_.size() < final_frames_;
  return record;
}

std::vector<OutputRecord> read_output_log(const std::filesystem::path& file, const can::CandumpTimestamp& start,
                                          std::int64_t step_ns, std::uint64_t final_frames,
                                          std::span<const std::string> interfaces, bool lenient,
                                          SkippedLines& skipped) {
  OutputLogReader reader(file, start, step_ns, final_frames, interfaces, lenient, skipped);
  std::vector<OutputRecord> outputs;
  while (std::optional<OutputRecord> record = reader.next()) outputs.push_back(*record);
  return outputs;
}

}  // namespace hilemu::hil
