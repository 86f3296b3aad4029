#pragma once
// `hilemu replay` without the command line: set a session up as the recording (or the options, for
// a plain log) says, refuse a recording whose files have changed, read the input, replay it in
// virtual time, write the output log, compare with the recording (--check), and build the summary.
// The verb only parses options into a ReplayRequest and prints the outcome.

#include <optional>
#include <string>
#include <vector>

#include "hil/replay/replay_input.hpp"
#include "hil/summary.hpp"

namespace hilemu::hil {

// --reorder-window's largest value: what the window holds is bounded (can::TimeOrderedFrames), but a
// log a minute out of order is not one recording.
inline constexpr double max_reorder_window_seconds = 60.0;

struct ReplayRequest {
  std::string source;  // a recording directory or a frame log of input frames
  std::string out;     // output log ("-": stdout; the extension picks the format, candump by default)
  bool check = false;  // compare with the recording's output.log
  bool lenient = false;
  bool accept_invalid_frames = false;
  // Plain logs (recordings replay with what they recorded; these override with a warning).
  std::string vehicle;
  std::string dbc;
  std::string mapping;
  std::string model;
  std::optional<double> step;
  std::optional<double> speed_kmh;
  std::optional<double> friction;
  std::string steering_mode;
  std::string road;    // --road: a plain log's road; a recording's (override, with a warning)
  std::string faults;  // --faults: a plain log's fault schedule; a recording's (override, with a warning)
  std::optional<double> duration;
  // --reorder-window: plain logs, seconds of time-stamp disorder put back in order (default_reorder_window).
  std::optional<double> reorder_window;
  std::vector<std::string> interfaces;  // --iface [BUS=]IFACE
  // --max-duration: the longest simulated span replayed, in s (default_max_replay_seconds).
  std::optional<double> max_duration;
  bool quiet = false;  // leave out the DBC and mapping warnings
};

struct ReplayOutcome {
  Summary summary{"", "hilemu replay"};
  std::vector<std::string> warnings;  // for stderr, in order (the model fault line last)
  std::string difference;             // --check: the first difference, decoded (empty when identical)
  SkippedLines skipped;               // --lenient: the lines left out, with where and why
  int exit_status = 0;                // 0, or 1 when --check found differences or the model faulted
};

// Throws hilemu::Error (exit status 2) for bad usage and bad input.
ReplayOutcome run_replay_request(const ReplayRequest& request);

}  // namespace hilemu::hil
