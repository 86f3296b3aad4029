#include "hil/replay/output_comparison.hpp"

#include <algorithm>
#include <tuple>

#include <fmt/format.h>

#include "can/candump_format.hpp"

namespace hilemu::hil {
namespace {

auto group_of(const OutputRecord& record) { return std::make_tuple(record.final, record.tick); }

// An error frame (an injected fault) with the class bits of an id is not that id's frame.
bool same_identity(const OutputRecord& a, const OutputRecord& b) {
  return a.frame.id == b.frame.id && a.frame.extended == b.frame.extended && a.error_frame == b.error_frame;
}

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

void OutputComparer::add_recorded(const OutputRecord& record) {
  recorded_.push_back(record);
  if (!record.final) last_recorded_tick_ = record.tick;
  compare_ready();
}

void OutputComparer::recorded_ended() {
  recorded_ended_ = true;
  compare_ready();
}

void OutputComparer::add_replayed(const OutputRecord& record) {
  replayed_.push_back(record);
  compare_ready();
}

void OutputComparer::compare_ready() {
  // Both streams are sorted by group: a group below the latest of each side is complete on both.
  // Once the recorded side has ended, every replayed group below the latest replayed one is.
  while (!replayed_.empty() || !recorded_.empty()) {
    const bool recorded_first =
        !recorded_.empty() && (replayed_.empty() || group_of(recorded_.front()) <= group_of(replayed_.front()));
    const auto group = recorded_first ? group_of(recorded_.front()) : group_of(replayed_.front());
    const bool recorded_past = recorded_ended_ || (!recorded_.empty() && group_of(recorded_.back()) > group);
    const bool replayed_past = !replayed_.empty() && group_of(replayed_.back()) > group;
    if (!recorded_past || !replayed_past) return;
    if (!complete_ && recorded_ended_ &&
        (std::get<0>(group) || std::get<1>(group) >= last_recorded_tick_.value_or(0))) {
      // Past the output log's last tick of a recording cut short: not compared (finish() drops it too).
      while (!replayed_.empty() && group_of(replayed_.front()) == group) replayed_.pop_front();
      while (!recorded_.empty() && group_of(recorded_.front()) == group) recorded_.pop_front();
      continue;
    }
    compare_group(recorded_, replayed_, group);
  }
}

void OutputComparer::compare_group(std::deque<OutputRecord>& recorded, std::deque<OutputRecord>& replayed,
                                   std::tuple<bool, std::uint64_t> group) {
  const auto note = [this](OutputDifference difference) {
    if (!result_.first) result_.first = std::move(difference);
  };
  std::size_t recorded_end = 0;
  while (recorded_end < recorded.size() && group_of(recorded[recorded_end]) == group) ++recorded_end;
  std::size_t replayed_end = 0;
  while (replayed_end < replayed.size() && group_of(replayed[replayed_end]) == group) ++replayed_end;
  const auto drop_group = [&] {
    for (std::size_t index = 0; index < recorded_end; ++index) recorded.pop_front();
    for (std::size_t index = 0; index < replayed_end; ++index) replayed.pop_front();
  };
  // The usual case, a replay as recorded: the same messages in the same order, compared pairwise.
  bool same_order = recorded_end == replayed_end;
  for (std::size_t index = 0; same_order && index < recorded_end; ++index) {
    same_order = recorded[index].channel == replayed[index].channel && same_identity(recorded[index], replayed[index]);
  }
  if (same_order) {
    for (std::size_t index = 0; index < recorded_end; ++index) {
      ++result_.compared;
      if (!(replayed[index].frame == recorded[index].frame)) {
        ++result_.differing;
        note({OutputDifference::Kind::differing, recorded[index], replayed[index]});
      }
    }
    drop_group();
    return;
  }
  used_.assign(replayed_end, false);
  for (std::size_t index = 0; index < recorded_end; ++index) {
    const OutputRecord& expected = recorded[index];
    std::optional<std::size_t> match;
    for (std::size_t candidate = 0; candidate < replayed_end; ++candidate) {
      if (!used_[candidate] && replayed[candidate].channel == expected.channel &&
          same_identity(replayed[candidate], expected)) {
        match = candidate;
        break;
      }
    }
    if (!match) {
      ++result_.missing;
      note({OutputDifference::Kind::missing, expected, std::nullopt});
      continue;
    }
    used_[*match] = true;
    ++result_.compared;
    if (!(replayed[*match].frame == expected.frame)) {
      ++result_.differing;
      note({OutputDifference::Kind::differing, expected, replayed[*match]});
    }
  }
  for (std::size_t candidate = 0; candidate < replayed_end; ++candidate) {
    if (used_[candidate]) continue;
    ++result_.extra;
    note({OutputDifference::Kind::extra, std::nullopt, replayed[candidate]});
  }
  drop_group();
}

OutputComparison OutputComparer::finish(std::uint64_t last_input_tick) {
  recorded_ended_ = true;
  compare_ready();
  if (!complete_) {
    // A recording cut short: compare only the ticks every file has in full.
    until_ = std::min(last_input_tick, last_recorded_tick_.value_or(last_input_tick));
    const auto after = [this](const OutputRecord& record) { return record.final || record.tick >= until_; };
    std::erase_if(recorded_, after);
    std::erase_if(replayed_, after);
  }
  while (!recorded_.empty() || !replayed_.empty()) {
    const bool recorded_first =
        !recorded_.empty() && (replayed_.empty() || group_of(recorded_.front()) <= group_of(replayed_.front()));
    compare_group(recorded_, replayed_, recorded_first ? group_of(recorded_.front()) : group_of(replayed_.front()));
  }
  return result_;
}

OutputComparison compare_outputs(const std::vector<OutputRecord>& recorded, const std::vector<OutputRecord>& replayed) {
  OutputComparer comparer(true);
  for (const OutputRecord& record : recorded) comparer.add_recorded(record);
  comparer.recorded_ended();
  for (const OutputRecord& record : replayed) comparer.add_replayed(record);
  return comparer.finish(0);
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
