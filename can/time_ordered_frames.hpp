#pragma once
// A frame log's frames in the order of their time stamps, within a window. A log of several buses
// written by one program holds frames a little out of time order: python-can's Logger over two
// interfaces writes each frame as its bus's thread hands it over, stamped on reception (up to tens of
// milliseconds back across the buses). A reader that applies frames in the order of time (a replay)
// reads such a log through this.
//
// Frames are held until a frame at least `window` later has been read (or the log ends), then handed
// out earliest first, frames of equal time in file order: the same order on every read of the same
// bytes. A frame earlier than one already handed out cannot be put in order any more: it comes out at
// once, with `Late` saying so, for the caller to refuse. In a log that goes back by less than the
// window that never happens; one bad frame far in the future only makes the frames after it come out
// as they are read, not late. Memory stays bounded: at most `max_held` frames are held; at the limit
// the earliest is handed out early (a dense log in order is not refused).
//
// A bad record (a line that does not parse: the reader's error, or a skipped record when lenient) and a
// frame without a time stamp are held in their place too, behind the frames read before them, so that
// the first problem found is the first in the file, as without the window.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <optional>
#include <vector>

#include "can/frame_log.hpp"

namespace hilemu::can {

class TimeOrderedFrames {
 public:
  // About 50 MB of held records (256 bytes each); a 1 Mbit/s bus carries about 9 000 frames a second.
  static constexpr std::size_t default_max_held = 200'000;

  // Of a frame that came out unordered: the frame handed out before it that is later than it.
  struct Late {
    std::chrono::nanoseconds applied_time{};
    FrameLogLocation applied_location;
  };

  // `reader` must outlive this. window >= 0 (0: frames must be in order), max_held >= 1.
  TimeOrderedFrames(FrameLogReader& reader, std::chrono::nanoseconds window, std::size_t max_held = default_max_held);

  // The next record, false at the end. `late` is set for a frame too far out of order, else reset.
  // Throws the reader's FrameLogError once the records before it are out. A record held has no `text`
  // (the line it was read from is gone).
  bool next(FrameLogRecord& record, std::optional<Late>& late);

  // Frames stamped earlier than a frame before them and put in order, and the most one was earlier.
  std::uint64_t reordered() const noexcept { return reordered_; }
  std::chrono::nanoseconds most_reordered() const noexcept { return most_reordered_; }
  std::chrono::nanoseconds window() const noexcept { return window_; }

 private:
  struct Held {
    std::int64_t time = 0;       // a frame's time stamp; a record without one: the latest time before it
    std::uint64_t sequence = 0;  // file order of equal times
    FrameLogRecord record;
  };
  struct Later {
    bool operator()(const Held& a, const Held& b) const noexcept {
      return a.time != b.time ? a.time > b.time : a.sequence > b.sequence;
    }
  };
  // Whether the earliest held record may go: no frame still to come can be earlier.
  bool earliest_settled() const;
  void hold(std::int64_t time, FrameLogRecord&& record);
  void hand_out_earliest(FrameLogRecord& record);

  FrameLogReader& reader_;
  std::chrono::nanoseconds window_;
  std::size_t max_held_;
  std::vector<Held> held_;  // a heap by Later: the earliest at the front
  FrameLogRecord incoming_;
  std::uint64_t sequence_ = 0;
  bool ended_ = false;
  std::exception_ptr error_;             // the reader's, thrown once the records before it are out
  std::optional<std::int64_t> latest_;   // ns, the latest time stamp read so far
  std::optional<std::int64_t> applied_;  // ns, the latest time stamp handed out
  FrameLogLocation applied_location_;
  std::uint64_t reordered_ = 0;
  std::chrono::nanoseconds most_reordered_{};
};

}  // namespace hilemu::can
