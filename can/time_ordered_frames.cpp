#include "can/time_ordered_frames.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

namespace hilemu::can {
namespace {

// a - b for a >= b, exact for any two 64-bit time stamps (the difference fits in 64 unsigned bits).
std::uint64_t difference(std::int64_t a, std::int64_t b) {
  return static_cast<std::uint64_t>(a) - static_cast<std::uint64_t>(b);
}

}  // namespace

TimeOrderedFrames::TimeOrderedFrames(FrameLogReader& reader, std::chrono::nanoseconds window, std::size_t max_held)
    : reader_(reader), window_(window), max_held_(max_held) {
  if (window.count() < 0) throw std::invalid_argument("the reorder window must not be negative");
}

bool TimeOrderedFrames::earliest_settled() const {
  // Every frame still to come is refused (Late) or at most `window` before the latest: the earliest
  // held may go once it is at least that far before the latest.
  return ended_ || difference(*latest_, held_.front().time) >= static_cast<std::uint64_t>(window_.count());
}

bool TimeOrderedFrames::next(FrameLogRecord& record, std::optional<Late>& late) {
  late.reset();
  for (;;) {
    if (!held_.empty() && earliest_settled()) {
      std::pop_heap(held_.begin(), held_.end(), Later{});
      record = std::move(held_.back().record);
      held_.pop_back();
      return true;
    }
    if (ended_) return false;
    if (!reader_.next(incoming_)) {
      ended_ = true;
      continue;
    }
    if (incoming_.kind != FrameLogRecordKind::frame || !incoming_.entry.time_known) {
      record = std::move(incoming_);
      return true;
    }
    const std::int64_t time = incoming_.entry.timed_frame.time.count();
    if (latest_ && time < *latest_) {
      const std::uint64_t earlier = difference(*latest_, time);
      if (earlier > static_cast<std::uint64_t>(window_.count())) {
        late = Late{std::chrono::nanoseconds(*latest_), latest_location_};
        record = std::move(incoming_);
        return true;
      }
      ++reordered_;
      most_reordered_ = std::max(most_reordered_, std::chrono::nanoseconds(static_cast<std::int64_t>(earlier)));
    } else {
      latest_ = time;
      latest_location_ = incoming_.location;
    }
    if (held_.size() >= max_held_) {
      throw FrameLogError(reader_.source(), incoming_.location,
                          "more than " + std::to_string(max_held_) +
                              " frames within the reorder window: too many to put in time order (a smaller "
                              "reorder window, or a log sorted by time)");
    }
    incoming_.text = {};
    held_.push_back(Held{time, sequence_++, std::move(incoming_)});
    std::push_heap(held_.begin(), held_.end(), Later{});
  }
}

}  // namespace hilemu::can
