#include "hil/replay/replay.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace hilemu::hil {

ReplayRun run_replay(Session& session, const ReplayInput& input) {
  ReplayRun run;
  run.outputs.reserve(static_cast<std::size_t>(input.last_tick + 1));
  std::size_t next = 0;
  std::uint64_t tick = 0;
  while (tick <= input.last_tick) {
    std::span<const can::TimedFrame> frames;
    if (next < input.ticks.size()) {
      const ReplayTick& entry = input.ticks[next];
      if (entry.skipped_before != 0 && tick + entry.skipped_before == entry.tick) tick = entry.tick;
      if (entry.tick == tick) {
        frames = std::span(input.frames).subspan(entry.first_frame, entry.frame_count);
        if (entry.timing) session.set_timing(*entry.timing);
        ++next;
      }
    }
    for (const can::TimedFrame& sent : session.tick(tick, frames)) {
      run.outputs.push_back({tick, sent.frame, sent.channel, false, 0});
    }
    ++run.ticks_run;
    ++tick;
  }
  if (input.finish) {
    const std::uint64_t last = session.last_tick().value_or(0);
    for (const can::TimedFrame& sent : session.finish())
      run.outputs.push_back({last, sent.frame, sent.channel, true, 0});
  }
  return run;
}

std::string format_output_log(const std::vector<OutputRecord>& outputs, const can::CandumpTimestamp& start,
                              std::int64_t step_ns, std::span<const std::string> interfaces) {
  std::string text;
  text.reserve(outputs.size() * 48);
  can::CandumpRecord record;
  for (const OutputRecord& output : outputs) {
    record.interface =
        interfaces.empty() ? std::string() : interfaces[std::min<std::size_t>(output.channel, interfaces.size() - 1)];
    record.timestamp = tick_timestamp(start, step_ns, output.tick);
    record.frame = output.frame;
    text += can::format_log_line(record);
    text += '\n';
  }
  return text;
}

std::vector<OutputRecord> read_output_log(const std::filesystem::path& file, const can::CandumpTimestamp& start,
                                          std::int64_t step_ns, std::uint64_t final_frames,
                                          std::span<const std::string> interfaces, bool lenient,
                                          std::vector<std::string>& skipped) {
  const TextLines lines = read_text_lines(file);
  std::vector<OutputRecord> outputs;
  outputs.reserve(lines.lines.size());
  const auto report = [&](std::string message) {
    if (!lenient) throw ReplayError(message);
    skipped.push_back(std::move(message));
  };
  for (const TextLines::Line& line : lines.lines) {
    const std::string_view text = lines.view(line);
    if (text.find_first_not_of(" \t") == std::string_view::npos) continue;
    const can::CandumpParseResult parsed = can::parse_candump_line(text);
    if (!parsed) {
      report(fmt::format("{}:{}:{}: error: {}{}", lines.path, line.number, parsed.column,
                         line.terminated ? "" : "truncated last line (no line end): ", parsed.error));
      continue;
    }
    const std::optional<std::uint64_t> tick =
        parsed.record->timestamp ? tick_of_timestamp(start, step_ns, *parsed.record->timestamp) : std::nullopt;
    if (!tick) {
      report(fmt::format("{}:{}:1: error: the timestamp is not a simulated time of this recording (before its START)",
                         lines.path, line.number));
      continue;
    }
    const std::optional<can::Channel> channel = channel_of_interface(interfaces, parsed.record->interface);
    if (!channel) {
      report(fmt::format("{}:{}: error: interface '{}' is none of the recording's buses ({})", lines.path, line.number,
                         parsed.record->interface, fmt::join(interfaces, ", ")));
      continue;
    }
    outputs.push_back({*tick, parsed.record->frame, *channel, false, line.number});
  }
  const std::size_t finals = std::min<std::size_t>(final_frames, outputs.size());
  for (std::size_t index = outputs.size() - finals; index < outputs.size(); ++index) outputs[index].final = true;
  return outputs;
}

}  // namespace hilemu::hil
