#include "can/frame_log.hpp"

#include <algorithm>

namespace hilemu::can {

namespace {

// An error frame is 8 bytes (CAN_ERR_DLC); python-can's candump writer leaves out the zero ones
// (`20000080#`), and an ASC's `SocketCAN 20000100#85` may too. The bytes not given are zero, as on
// the bus: every reader gives, and every writer writes, all 8.
bool is_short_error_frame(const TimedFrame& timed) {
  const Frame& frame = timed.frame;
  return timed.error_frame && frame.length < Frame::max_classic_length && !frame.fd && !frame.remote;
}

void pad_error_frame(TimedFrame& timed) {
  Frame& frame = timed.frame;
  std::fill(frame.data.begin() + frame.length, frame.data.begin() + Frame::max_classic_length, std::uint8_t{0});
  frame.length = Frame::max_classic_length;
}

}  // namespace

std::string format_location(std::string_view source, const FrameLogLocation& location) {
  std::string text(source);
  if (location.line == 0) return text + ": byte offset " + std::to_string(location.byte_offset);
  text += ':' + std::to_string(location.line);
  if (location.column != 0) text += ':' + std::to_string(location.column);
  return text;
}

namespace {

std::string error_message(std::string_view source, const std::optional<FrameLogLocation>& location,
                          std::string_view reason) {
  std::string text = location ? format_location(source, *location) : std::string(source);
  text += ": error: ";
  text += reason;
  return text;
}

}  // namespace

FrameLogError::FrameLogError(std::string source, std::optional<FrameLogLocation> location, std::string reason)
    : std::runtime_error(error_message(source, location, reason)),
      source_(std::move(source)),
      location_(location),
      reason_(std::move(reason)) {}

ChannelNames::ChannelNames(std::vector<std::string> names, Unknown unknown)
    : names_(std::move(names)), unknown_(unknown) {
  if (names_.size() > max_channels) names_.resize(max_channels);
}

std::optional<Channel> ChannelNames::find(std::string_view name) const {
  const auto found = std::find(names_.begin(), names_.end(), name);
  if (found == names_.end()) return std::nullopt;
  return static_cast<Channel>(found - names_.begin());
}

std::optional<Channel> ChannelNames::resolve(std::string_view name) {
  if (const auto channel = find(name)) return channel;
  if (unknown_ == Unknown::reject || names_.size() >= max_channels) return std::nullopt;
  names_.emplace_back(name);
  return static_cast<Channel>(names_.size() - 1);
}

const std::string* ChannelNames::name(Channel channel) const {
  return channel < names_.size() ? &names_[channel] : nullptr;
}

std::string ChannelNames::why_rejected(std::string_view name) const {
  if (unknown_ == Unknown::add) {
    return "channel '" + std::string(name) + "' is one too many: a log has at most " + std::to_string(max_channels) +
           " channel names";
  }
  std::string known;
  for (const std::string& each : names_) known += (known.empty() ? "" : ", ") + each;
  return "channel '" + std::string(name) + "' is not one of the channels given (" +
         (known.empty() ? std::string("none") : known) + ")";
}

bool FrameLogReader::next(FrameLogRecord& record) {
  record.kind = FrameLogRecordKind::other;
  record.location = {};
  record.text = {};
  record.problem.clear();
  record.unterminated = false;
  if (!read(record)) return false;
  ++statistics_.records;
  if (record.kind == FrameLogRecordKind::frame) {
    if (is_short_error_frame(record.entry.timed_frame)) pad_error_frame(record.entry.timed_frame);
    if (const auto channel = options_.channels.resolve(record.entry.channel_name)) {
      record.entry.timed_frame.channel = *channel;
    } else {
      record.kind = FrameLogRecordKind::skipped;
      record.problem = options_.channels.why_rejected(record.entry.channel_name);
    }
  }
  switch (record.kind) {
    case FrameLogRecordKind::frame:
      ++statistics_.frames;
      if (record.entry.timed_frame.error_frame) ++statistics_.error_frames;
      break;
    case FrameLogRecordKind::other:
      ++statistics_.other;
      break;
    case FrameLogRecordKind::skipped: {
      FrameLogError error(source_, record.location, record.problem);
      if (!options_.lenient) throw error;
      ++statistics_.skipped;
      if (problems_.size() < options_.max_listed_problems) problems_.push_back(std::move(error));
      break;
    }
  }
  return true;
}

bool FrameLogReader::next_frame(FrameLogRecord& record) {
  while (next(record)) {
    if (record.kind == FrameLogRecordKind::frame) return true;
  }
  return false;
}

void FrameLogWriter::write(const FrameLogEntry& entry) {
  std::string_view name = entry.channel_name;
  if (name.empty()) {
    const std::string* known = options_.channels.name(entry.timed_frame.channel);
    if (known == nullptr || known->empty()) {
      throw output_error("channel " + std::to_string(entry.timed_frame.channel) +
                         " has no name (give the entry's channel_name, or the writer's channel names)");
    }
    name = *known;
  }
  if (is_short_error_frame(entry.timed_frame)) {
    FrameLogEntry padded = entry;
    pad_error_frame(padded.timed_frame);
    write_entry(padded, name);
  } else {
    write_entry(entry, name);
  }
  ++entries_written_;
}

}  // namespace hilemu::can
