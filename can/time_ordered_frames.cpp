#include "can/time_ordered_frames.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <utility>

namespace hilemu::can {
namespace {

// a - b for a >= b, exact for any two 64-bit time stamps (the difference fits in 64 unsigned bits).
std::uint64_t difference(std::int64_t a, std::int64_t b) {
  return static_cast<std::uint64_t>(a) - static_cast<std::uint64_t>(b);
}

bool has_time(const FrameLogRecord& record) {
  return record.kind == FrameLogRecordKind::frame && record.entry.time_known;
}

}  // namespace

TimeOrderedFrames::TimeOrderedFrames(FrameLogReader& reader, std::chrono::nanoseconds window, std::size_t max_held)
    : reader_(reader), window_(window), max_held_(std::max<std::size_t>(max_held, 1)) {
  if (window.count() < 0) throw std::invalid_argument("the reorder window must not be negative");
}

bool TimeOrderedFrames::earliest_settled() const {
  // A frame still to come that is earlier than one handed out is late; the earliest held may go once
  // it is at least the window before the latest read (every frame to come within the window is later).
  if (ended_ || !latest_) return true;
  const std::int64_t earliest = held_.front().time;
  return earliest <= *latest_ && difference(*latest_, earliest) >= static_cast<std::uint64_t>(window_.count());
}

void TimeOrderedFrames::hold(std::int64_t time, FrameLogRecord&& record) {
  record.text = {};
  held_.push_back(Held{time, sequence_++, std::move(record)});
  std::push_heap(held_.begin(), held_.end(), Later{});
}

void TimeOrderedFrames::hand_out_earliest(FrameLogRecord& record) {
  std::pop_heap(held_.begin(), held_.end(), Later{});
  record = std::move(held_.back().record);
  held_.pop_back();
  if (has_time(record)) {
    // Never earlier than the last one: every frame held was at least that late when it came (else late).
    applied_ = record.entry.timed_frame.time.count();
    applied_location_ = record.location;
  }
}

bool TimeOrderedFrames::next(FrameLogRecord& record, std::optional<Late>& late) {
  late.reset();
  for (;;) {
    if (!held_.empty() && (earliest_settled() || held_.size() >= max_held_)) {
      hand_out_earliest(record);
      return true;
    }
    if (ended_) {
      if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
      return false;
    }
    try {
      if (!reader_.next(incoming_)) {
        ended_ = true;
        continue;
      }
    } catch (const FrameLogError&) {
      // After the records before it, as the reader would have stopped there without the window.
      error_ = std::current_exception();
      ended_ = true;
      continue;
    }
    if (!has_time(incoming_)) {
      if (incoming_.kind == FrameLogRecordKind::other) {
        record = std::move(incoming_);  // a comment or header: nothing to check, nothing to order
        return true;
      }
      // A bad record or a frame without a time stamp: behind every frame read before it.
      hold(latest_.value_or(std::numeric_limits<std::int64_t>::min()), std::move(incoming_));
      continue;
    }
    const std::int64_t time = incoming_.entry.timed_frame.time.count();
    if (applied_ && time < *applied_) {
      late = Late{std::chrono::nanoseconds(*applied_), applied_location_};
      record = std::move(incoming_);
      return true;
    }
    if (latest_ && time < *latest_) {
      ++reordered_;
      most_reordered_ =
          std::max(most_reordered_, std::chrono::nanoseconds(static_cast<std::int64_t>(difference(*latest_, time))));
    } else {
      latest_ = time;
    }
    hold(time, std::move(incoming_));
  }
}

}  // namespace hilemu::can
