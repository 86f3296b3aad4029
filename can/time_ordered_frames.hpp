#pragma once
// A frame log's frames in the order of their time stamps, within a window. A log of several buses
// written by one program holds frames a little out of time order: python-can's Logger over two
// interfaces writes each frame as its bus's thread hands it over, stamped on reception (up to tens of
// milliseconds back across the buses). A replay applies frames in the order of time, so it reads such
// a log through this.
//
// Frames are held until a frame at least `window` later has been read (or the log ends), then handed
// out earliest first, frames of equal time in file order: the same order on every read of the same
// bytes. A frame more than `window` earlier than the latest frame before it cannot be put in order by
// what is held: it comes out at once, with `Late` saying so, for the caller to refuse. Records that
// are not frames with a time stamp (other, skipped, a frame without a time) come out as read. Memory
// stays bounded: holding more than `max_held` frames at once is an error at the frame.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "can/frame_log.hpp"

namespace hilemu::can {

class TimeOrderedFrames {
 public:
  // About 50 MB of held records (256 bytes each); a 1 Mbit/s bus carries about 9 000 frames a second.
  static constexpr std::size_t default_max_held = 200'000;

  // Of a frame that came out unordered: the latest frame before it, which it is more than the window
  // earlier than.
  struct Late {
    std::chrono::nanoseconds latest_time{};
    FrameLogLocation latest_location;
  };

  // `reader` must outlive this. window >= 0 (0: frames must be in order).
  TimeOrderedFrames(FrameLogReader& reader, std::chrono::nanoseconds window, std::size_t max_held = default_max_held);

  // The next record, false at the end. `late` is set for a frame too far out of order, else reset.
  // Throws FrameLogError (the reader's, or more than max_held frames within the window). A record held
  // has no `text` (the line it was read from is gone).
  bool next(FrameLogRecord& record, std::optional<Late>& late);

  // Frames stamped earlier than a frame before them and put in order, and the most one was earlier.
  std::uint64_t reordered() const noexcept { return reordered_; }
  std::chrono::nanoseconds most_reordered() const noexcept { return most_reordered_; }
  std::chrono::nanoseconds window() const noexcept { return window_; }

 private:
  struct Held {
    std::int64_t time = 0;
    std::uint64_t sequence = 0;  // file order of equal times
    FrameLogRecord record;
  };
  struct Later {
    bool operator()(const Held& a, const Held& b) const noexcept {
      return a.time != b.time ? a.time > b.time : a.sequence > b.sequence;
    }
  };
  // Whether the earliest held frame may go: no frame still to come can be earlier.
  bool earliest_settled() const;

  FrameLogReader& reader_;
  std::chrono::nanoseconds window_;
  std::size_t max_held_;
  std::vector<Held> held_;  // a heap by Later: the earliest at the front
  FrameLogRecord incoming_;
  std::uint64_t sequence_ = 0;
  bool ended_ = false;
  std::optional<std::int64_t> latest_;  // ns, the latest time stamp read so far
  FrameLogLocation latest_location_;
  std::uint64_t reordered_ = 0;
  std::chrono::nanoseconds most_reordered_{};
};

}  // namespace hilemu::can
