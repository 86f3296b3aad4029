#pragma once
// What a replay feeds the session: the received frames, the ticks they are applied in, skipped ticks,
// timing figures and where to stop. Read twice, and held neither time: the first pass, before the
// first tick, checks every line and finds where the run ends (so a bad line stops the replay before
// it starts); the walk over the ticks (tick_walk.hpp) reads the files again as it goes, a block of
// ticks ahead, and refuses a block that is not what the first pass read (the file changed). Memory is
// a block's frames, whatever the length of the input. Two sources:
//
//   a recording (`hilemu run --record DIR`): exactly what the live session consumed, tick by tick,
//     from ticks.log and input.log (recording.hpp);
//   a plain `candump -l` log of input frames (a real car, a script, by hand): a frame stamped t is
//     applied in tick n = ceil((t - t_first) / step), the tick whose deadline t_first + n * step is
//     the first at or after it, i.e. a frame stamped in (t(n-1), t(n)] goes into tick n; this is what
//     the live loop does (it drains, at each deadline, what arrived since the previous one).
//
// Bad input is reported as `file:line[:column]: error: ...`: the first problem stops the read, or,
// when lenient, every line in error is skipped, counted and (the first SkippedLines::max_listed) listed
// (ReplayInput::skipped).

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "can/candump_format.hpp"
#include "can/timed_frame.hpp"
#include "common/error.hpp"
#include "dbc/database.hpp"
#include "hil/input_monitor.hpp"
#include "hil/replay/recording.hpp"
#include "hil/status_frame.hpp"

namespace hilemu::hil {

// An input replay cannot use (a log that does not parse, a recording that does not match): exit
// status 2; the message starts with `file[:line]: error:`.
class ReplayError : public Error {
 public:
  using Error::Error;
};

// python-can's Logger over several buses writes frames up to tens of milliseconds out of order; a log
// further out of order than a second is not one recording (two logs joined?), and is refused.
inline constexpr std::chrono::nanoseconds default_reorder_window = std::chrono::seconds(1);

struct ReplayReadOptions {
  bool lenient = false;
  // Plain logs: frames whose id the database does not define, or whose length is not the
  // message's, are errors (the log does not match the DBC) unless this is set; then they reach the
  // session like on a live bus, which rejects and counts them (status frame, summary).
  bool accept_invalid_frames = false;
  std::optional<std::uint64_t> tick_count;  // plain logs: run ticks 0 .. tick_count-1 (--duration)
  // Plain logs: frames up to this much earlier than a frame before them are replayed in time order
  // (can/time_ordered_frames.hpp: a log of several buses written as they came); a frame further back
  // is an error at its line. 0: the log must be in time order.
  std::chrono::nanoseconds reorder_window = default_reorder_window;
  // Plain logs of several buses: the interface of each bus (by channel); a frame goes to the bus
  // whose interface its line names. With one bus (or none given) every frame is on bus 0.
  std::vector<std::string> interfaces;
  // The limit on the simulated span of a replay: the last tick run may be at most this (tick x step
  // of simulated time); nullopt: default_max_replay_seconds at the step. A plain log whose frames
  // span more, a recording with an END/R/S/T/D tick beyond it, are refused with a located error
  // (lenient: the line is skipped). The session steps the model through every tick, idle or not, so
  // time grows with the span, not the input: two frames a year apart would otherwise run 3e10 ticks.
  std::optional<std::uint64_t> max_ticks;
};

// The default limit on the simulated span of a replay (hilemu replay --max-duration raises it): one
// hour, 3.6e6 ticks at 1 kHz, a few seconds of CPU.
inline constexpr double default_max_replay_seconds = 3600.0;

// The limit in ticks: options.max_ticks, or default_max_replay_seconds at the step.
std::uint64_t max_replay_ticks(const ReplayReadOptions& options, std::int64_t step_ns);
// `seconds` (positive, finite: a UsageError otherwise) of simulated time in whole ticks of the step.
std::uint64_t max_ticks_of_seconds(double seconds, std::int64_t step_ns);

// One tick with something to apply.
struct ReplayTick {
  std::uint64_t tick = 0;
  std::uint64_t skipped_before = 0;     // ticks tick-skipped_before .. tick-1 never ran
  std::optional<TimingFigures> timing;  // set_timing() before this tick
  std::vector<can::TimedFrame> frames;  // applied in this tick, in order
};

// The most frames a replay applies in one tick. The live loop drains at most 4096 a tick (all buses;
// a 1 Mbit/s bus carries about 9 in 1 ms): a recording's tick with more, or a plain log with more
// stamped within one step (a log without real time stamps), is refused at the line. It bounds what a
// tick holds, and so the memory of a replay.
inline constexpr std::size_t max_replay_frames_per_tick = 65536;

// The ticks of an input with something to apply, strictly ascending, one at a time.
class ReplayTickReader {
 public:
  virtual ~ReplayTickReader() = default;
  // The next one into `tick` (its vectors reused), or false after the last.
  virtual bool next(ReplayTick& tick) = 0;
};

// Where an input's ticks come from: each walk over them opens a reader of its own.
class ReplayTickSource {
 public:
  virtual ~ReplayTickSource() = default;
  virtual std::unique_ptr<ReplayTickReader> open() const = 0;
};

// Ticks held in memory: an input a program makes (tests, fuzzers), not a file.
class ReplayTickList final : public ReplayTickSource {
 public:
  explicit ReplayTickList(std::vector<ReplayTick> ticks) : ticks_(std::move(ticks)) {}
  std::unique_ptr<ReplayTickReader> open() const override;

 private:
  std::vector<ReplayTick> ticks_;
};

// The lines --lenient left out: every one counted, the first max_listed kept with where and why. A log
// of garbage is millions of bad lines: a list of them would grow with the file (and nobody reads it).
struct SkippedLines {
  static constexpr std::size_t max_listed = 1000;
  std::vector<std::string> listed;  // "file:line[:column]: error: ...", in the order found
  std::uint64_t count = 0;          // all of them, listed or not
  void add(std::string message) {
    ++count;
    if (listed.size() < max_listed) listed.push_back(std::move(message));
  }
  void add(SkippedLines&& other) {
    for (std::string& message : other.listed) add(std::move(message));
    count += other.count - other.listed.size();
  }
};

struct ReplayInput {
  std::shared_ptr<const ReplayTickSource> ticks;  // read again by each walk; the first pass kept none
  std::uint64_t frame_count = 0;                  // frames applied, in all the ticks
  std::uint64_t last_tick = 0;                    // ticks 0 .. last_tick run (except the skipped ones)
  bool finish = true;                             // finish() after the last tick (the recording has its frames)
  std::uint64_t finish_frames = 0;                // recordings: how many lines at the end of output.log finish() sent
  bool ended = true;                              // recordings: ticks.log has its END record
  can::CandumpTimestamp start;                    // simulated time 0 (output stamps: start + tick * step)
  std::int64_t step_ns = 0;
  std::vector<std::string> interfaces;  // by channel, for the output log lines
  SkippedLines skipped;                 // lenient: the lines left out, with their file:line and why
  std::vector<std::string> warnings;
  std::uint64_t lines_read = 0;
  std::uint64_t error_frames = 0;  // plain logs: CAN error frames (bus events live, not inputs)
};

// The longest line of a recording's ticks.log read (its records are under 200 bytes): a longer one is
// a located error, passed over without being kept.
inline constexpr std::size_t max_ticks_log_line_bytes = 1024;

// The channel of a log line's interface: the only bus when there is one (whatever the name), else
// the bus with that interface; nullopt when none has it.
std::optional<can::Channel> channel_of_interface(std::span<const std::string> interfaces, std::string_view interface);

// The first pass over a recording or a plain log; the files are read again by each walk, so they must
// stay as they are until the replay ends, and `database` must outlive the input.
ReplayInput read_recording_input(const std::filesystem::path& directory, const RecordingConfig& config,
                                 const ReplayReadOptions& options);
ReplayInput read_plain_log(const std::filesystem::path& log, const dbc::Database& database, std::int64_t step_ns,
                           const ReplayReadOptions& options);

}  // namespace hilemu::hil
