#include "hil/replay/output_comparison.hpp"

#include <tuple>

#include <fmt/format.h>

#include "can/candump_format.hpp"

namespace hilemu::hil {
namespace {

auto group_of(const OutputRecord& record) { return std::make_tuple(record.final, record.tick); }

bool same_identity(const Frame& a, const Frame& b) { return a.id == b.id && a.extended == b.extended; }

std::string frame_name(const Frame& frame, const dbc::Database& database) {
  const dbc::Message* message = database.find_message(frame);
  const std::string id = frame.extended ? fmt::format("0x{:08X}", frame.id) : fmt::format("0x{:03X}", frame.id);
  return message != nullptr ? fmt::format("{} ({})", message->name(), id) : id;
}

struct Decoded {
  std::vector<double> values;
  std::vector<dbc::SignalState> states;
  const dbc::Message* message = nullptr;
};

Decoded decode(const Frame& frame, const dbc::Database& database) {
  Decoded decoded;
  decoded.values.assign(database.max_signal_count(), 0.0);
  decoded.states.assign(database.max_signal_count(), dbc::SignalState::missing);
  decoded.message = database.decode(frame, decoded.values, decoded.states).message;
  return decoded;
}

}  // namespace

OutputComparison compare_outputs(const std::vector<OutputRecord>& recorded, const std::vector<OutputRecord>& replayed) {
  OutputComparison result;
  const auto note = [&result](OutputDifference difference) {
    if (!result.first) result.first = std::move(difference);
  };
  std::size_t recorded_index = 0;
  std::size_t replayed_index = 0;
  std::vector<bool> used;
  while (recorded_index < recorded.size() || replayed_index < replayed.size()) {
    const auto group =
        recorded_index < recorded.size() && (replayed_index >= replayed.size() ||
                                             group_of(recorded[recorded_index]) <= group_of(replayed[replayed_index]))
            ? group_of(recorded[recorded_index])
            : group_of(replayed[replayed_index]);
    std::size_t recorded_end = recorded_index;
    while (recorded_end < recorded.size() && group_of(recorded[recorded_end]) == group) ++recorded_end;
    std::size_t replayed_end = replayed_index;
    while (replayed_end < replayed.size() && group_of(replayed[replayed_end]) == group) ++replayed_end;
    used.assign(replayed_end - replayed_index, false);
    for (std::size_t index = recorded_index; index < recorded_end; ++index) {
      const OutputRecord& expected = recorded[index];
      std::optional<std::size_t> match;
      for (std::size_t candidate = replayed_index; candidate < replayed_end; ++candidate) {
        if (!used[candidate - replayed_index] && replayed[candidate].channel == expected.channel &&
            same_identity(replayed[candidate].frame, expected.frame)) {
          match = candidate;
          break;
        }
      }
      if (!match) {
        ++result.missing;
        note({OutputDifference::Kind::missing, expected, std::nullopt});
        continue;
      }
      used[*match - replayed_index] = true;
      ++result.compared;
      if (!(replayed[*match].frame == expected.frame)) {
        ++result.differing;
        note({OutputDifference::Kind::differing, expected, replayed[*match]});
      }
    }
    for (std::size_t candidate = replayed_index; candidate < replayed_end; ++candidate) {
      if (used[candidate - replayed_index]) continue;
      ++result.extra;
      note({OutputDifference::Kind::extra, std::nullopt, replayed[candidate]});
    }
    recorded_index = recorded_end;
    replayed_index = replayed_end;
  }
  return result;
}

std::string describe(const OutputDifference& difference, const dbc::Database& database,
                     const std::string& recorded_file, std::int64_t step_ns) {
  const OutputRecord& any = difference.recorded ? *difference.recorded : *difference.replayed;
  std::string text;
  const double seconds = static_cast<double>(any.tick) * static_cast<double>(step_ns) * 1e-9;
  std::string where =
      fmt::format("tick {} (simulated time {:.6f} s{})", any.tick, seconds, any.final ? ", finish()" : "");
  if (difference.recorded && difference.recorded->line != 0) {
    where += fmt::format(", {}:{}", recorded_file, difference.recorded->line);
  }
  const std::string name = frame_name(any.frame, database);
  switch (difference.kind) {
    case OutputDifference::Kind::differing:
      text += fmt::format("first difference: {}: {}\n  recorded {}\n  replayed {}\n", where, name,
                          can::format_cansend_frame(difference.recorded->frame),
                          can::format_cansend_frame(difference.replayed->frame));
      break;
    case OutputDifference::Kind::missing:
      text += fmt::format("first difference: {}: {} recorded but not sent by the replay\n  recorded {}\n", where, name,
                          can::format_cansend_frame(difference.recorded->frame));
      break;
    case OutputDifference::Kind::extra:
      text += fmt::format("first difference: {}: {} sent by the replay but not recorded\n  replayed {}\n", where, name,
                          can::format_cansend_frame(difference.replayed->frame));
      break;
  }
  const Decoded recorded = difference.recorded ? decode(difference.recorded->frame, database) : Decoded{};
  const Decoded replayed = difference.replayed ? decode(difference.replayed->frame, database) : Decoded{};
  const dbc::Message* message = recorded.message != nullptr ? recorded.message : replayed.message;
  if (message == nullptr) return text;
  std::string heading = fmt::format("  {:<32} {:>16} {:>16}", "signal", difference.recorded ? "recorded" : "",
                                    difference.replayed ? "replayed" : "");
  heading.erase(heading.find_last_not_of(' ') + 1);
  text += heading + '\n';
  const auto value = [](const Decoded& decoded, std::size_t index) -> std::string {
    if (decoded.message == nullptr) return "";
    if (decoded.states[index] == dbc::SignalState::inactive) return "(inactive)";
    if (decoded.states[index] == dbc::SignalState::missing) return "(missing)";
    return fmt::format("{:.10g}", decoded.values[index]);
  };
  const auto signals = message->signals();
  for (std::size_t index = 0; index < signals.size(); ++index) {
    const std::string left = value(recorded, index);
    const std::string right = value(replayed, index);
    if (left == "(inactive)" && (right.empty() || right == "(inactive)")) continue;
    const bool differs = recorded.message != nullptr && replayed.message != nullptr && left != right;
    std::string row = fmt::format("  {:<32} {:>16} {:>16} {}{}", signals[index].name(), left, right,
                                  signals[index].unit(), differs ? "   <- differs" : "");
    row.erase(row.find_last_not_of(' ') + 1);
    text += row + '\n';
  }
  return text;
}

}  // namespace hilemu::hil
