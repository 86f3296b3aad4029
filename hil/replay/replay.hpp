#pragma once
// The replay itself: a fresh Session fed with a ReplayInput (replay_input.hpp) tick by tick in
// virtual time, as fast as the machine goes. The tick indices, the frames of each tick, the skipped
// ticks and the timing figures are the live run's, so the session computes the same bytes
// (session.hpp: its only notion of time is the tick index). No clock is read: a FixedStepLoop
// on a VirtualClock would add nothing but the same indices.
//
// The output log has the format of a recording's output.log: `candump -l` lines stamped
// start + tick * step, finish() frames last.

#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "can/frame.hpp"
#include "can/frame_log.hpp"
#include "hil/control/command.hpp"
#include "hil/replay/control_log.hpp"
#include "hil/replay/replay_input.hpp"
#include "hil/session.hpp"

namespace hilemu::hil {

struct OutputRecord {
  std::uint64_t tick = 0;
  Frame frame;
  can::Channel channel = 0;  // its bus
  bool final = false;        // sent by finish()
  std::size_t line = 0;      // in the log it was read from (0: computed)
  bool error_frame = false;  // an error frame (an injected fault): frame.id holds the error classes
};

struct ReplayRun {
  std::vector<OutputRecord> outputs;  // empty when they went to a sink
  std::uint64_t ticks_run = 0;
  std::uint64_t frames_sent = 0;
  std::uint64_t commands_applied = 0;  // control.log's
  std::uint64_t marker_count = 0;
  std::vector<std::string> markers;           // "tick N: text", in order: the first max_listed_replay_notes
  std::vector<std::string> command_failures;  // "control.log:LINE: ...": refused in replay (cannot happen)
};

// Markers and refusals a replay lists (a day's soak run may hold a million markers; all are counted).
inline constexpr std::size_t max_listed_replay_notes = 100;

// Runs `session` (fresh, at tick 0) through every tick of `input`, keeping every output.
ReplayRun run_replay(Session& session, const ReplayInput& input);
// The same, handing each output to `sink` as it is sent and keeping none: memory follows the input,
// not the simulated span (hilemu replay --out without --check).
using OutputSink = std::function<void(const OutputRecord&)>;
ReplayRun run_replay(Session& session, const ReplayInput& input, const OutputSink& sink);
// The same with the recording's control commands (null: none), each applied before its tick as live.
ReplayRun run_replay(Session& session, const ReplayInput& input, const OutputSink& sink, ControlLog* commands);

// One record of an output log through the frame-log seam (as write_output_log writes each).
void write_output_record(can::FrameLogWriter& writer, const OutputRecord& output, const can::CandumpTimestamp& start,
                         std::int64_t step_ns, std::span<const std::string> interfaces);
// An output log through the frame-log seam: one entry per record, stamped start + tick * step,
// naming its bus's interface (`interfaces` by channel).
void write_output_log(can::FrameLogWriter& writer, const std::vector<OutputRecord>& outputs,
                      const can::CandumpTimestamp& start, std::int64_t step_ns,
                      std::span<const std::string> interfaces);
// The same as candump text (what output.log holds).
std::string format_output_log(const std::vector<OutputRecord>& outputs, const can::CandumpTimestamp& start,
                              std::int64_t step_ns, std::span<const std::string> interfaces);

// A recording's output.log read one record at a time (the last `final_frames` lines are the
// finish() frames): memory is that many records, whatever the file's length, so `--check` compares
// an hour of outputs as it replays them. Problems as file:line:column errors (ReplayError), or
// skipped and listed in `skipped` when lenient. Each line's interface gives its channel
// (channel_of_interface). The reader must not outlive `interfaces` or `skipped`.
class OutputLogReader {
 public:
  OutputLogReader(const std::filesystem::path& file, const can::CandumpTimestamp& start, std::int64_t step_ns,
                  std::uint64_t final_frames, std::span<const std::string> interfaces, bool lenient,
                  SkippedLines& skipped);
  ~OutputLogReader();
  OutputLogReader(const OutputLogReader&) = delete;
  OutputLogReader& operator=(const OutputLogReader&) = delete;

  // The next record in file order, or nothing at the end.
  std::optional<OutputRecord> next();

 private:
  bool read_one();  // one more frame record into lookahead_, false at the end of the file

  std::string path_;
  can::CandumpTimestamp start_;
  std::int64_t step_ns_;
  std::uint64_t final_frames_;
  std::span<const std::string> interfaces_;
  bool lenient_;
  SkippedLines& skipped_;
  std::unique_ptr<can::FrameLogReader> reader_;
  std::deque<OutputRecord> lookahead_;  // up to final_frames + 1: which are the last is known only at the end
  bool at_end_ = false;
};

// The whole output.log at once (tests, small files): OutputLogReader until the end.
std::vector<OutputRecord> read_output_log(const std::filesystem::path& file, const can::CandumpTimestamp& start,
                                          std::int64_t step_ns, std::uint64_t final_frames,
                                          std::span<const std::string> interfaces, bool lenient, SkippedLines& skipped);

}  // namespace hilemu::hil
