#pragma once
// The files of a recording directory (`hilemu run --record DIR`) and their text formats, shared by
// the recorder that writes them and the replay that reads them (docs/replay.md has the full story):
//
//   input.log    every received frame, `candump -l` with the kernel's CLOCK_REALTIME stamp: exactly
//                what `canplayer -I` plays (no extra fields)
//   output.log   every frame the session sent, `candump -l`, stamped with the simulated time of its
//                tick: start_time + tick * step; the finish() frames last
//   ticks.log    how the session consumed input.log: which tick applied which lines, skipped ticks,
//                the timing figures fed by set_timing(), the end (one record per line, below)
//   faults.toml  hilemu run --faults only: a copy of the fault schedule (docs/faults.md)
//   config.toml  the set-up: version, DBC / mapping / preset (and road) files and their SHA-256, step, options,
//                and the outcome (ticks, frames, drops)
//
// ticks.log records (fields separated by one space; ticks ascending; for one tick in this order):
//   START <sec.usec> <step_ns>           first line: the time base of output.log
//   D <tick> <ticks> <frames>            the recorder's buffer was full: that many ticks (and frames)
//                                        before <tick> are NOT recorded (the recording is incomplete)
//   S <tick> <count>                     ticks <tick>-<count> .. <tick>-1 never ran (loop overrun)
//   T <tick> <p99_s> <max_s> <overruns> <skipped>   set_timing() before <tick>
//   R <tick> <count>                     tick <tick> applied the next <count> lines of input.log
//   END <tick> <count>                   the last tick run; finish() sent the last <count> lines of
//                                        output.log. Missing: the run was killed or crashed.
// Every tick from 0 to the END tick ran, except the skipped ones; ticks without a record ran with no
// received frame. Numbers are decimal; seconds are written in the shortest form that reads back to
// the same double.

#include <array>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "can/candump_format.hpp"
#include "common/error.hpp"
#include "hil/session_setup.hpp"
#include "hil/status_frame.hpp"

namespace hilemu::hil {

inline constexpr std::string_view recording_input_file = "input.log";
inline constexpr std::string_view recording_output_file = "output.log";
// The frame logs of a recording, in the format config.toml's `log_format` names: candump (input.log,
// output.log: what canplayer plays; the default and the byte-exact reference) or Vector BLF
// (input.blf, output.blf: `hilemu run --record-format blf`, for CANoe and the ECU team's tools). Both
// hold the same frames, times and order; ticks.log's R records count frames of either.
struct RecordingLogs {
  std::string_view format;  // the frame-log format's name (can/frame_log_formats.hpp)
  std::string_view input;
  std::string_view output;
};
inline constexpr RecordingLogs candump_recording_logs{"candump", recording_input_file, recording_output_file};
inline constexpr RecordingLogs blf_recording_logs{"blf", "input.blf", "output.blf"};
// The logs of `format` ("candump", "blf"), nullptr for a format recordings are not written in.
const RecordingLogs* find_recording_logs(std::string_view format);
// The format names recordings are written in, for messages: "candump, blf".
std::string recording_log_format_names();
// The frame-log format of a recording's log by its name (input.blf: "blf"; any other: "candump").
std::string_view recording_log_format_of(const std::filesystem::path& file);
inline constexpr std::string_view recording_ticks_file = "ticks.log";
inline constexpr std::string_view recording_config_file = "config.toml";
// The fault schedule of a run with --faults, copied into the recording (docs/faults.md).
inline constexpr std::string_view recording_faults_file = "faults.toml";
// The live control commands that changed the run (docs/control.md): `<tick> <compact JSON>` a line,
// each applied before that tick; replay applies them at the same ticks. Absent in older recordings.
inline constexpr std::string_view recording_control_file = "control.log";
// 2: the run's buses as [[buses]] (name, interface); 1 (read, no longer written): one `interface`.
inline constexpr int recording_format_version = 2;
// Every name of a file a recording may hold, whatever its log format (the recorder refuses a
// directory that holds one; hilemu replay --out refuses to overwrite one).
inline constexpr std::array<std::string_view, 9> recording_file_names = {
    recording_config_file,  "config.toml.tmp",        recording_input_file,
    recording_output_file,  recording_ticks_file,     recording_faults_file,
    recording_control_file, blf_recording_logs.input, blf_recording_logs.output};

// A problem with a recording's files (reading one, or creating one): exit status 2. Reading, the
// message starts with `file:line[:column]: error:`.
class RecordingError : public Error {
 public:
  using Error::Error;
};

// Where a value stands in config.toml (1-based; line 0: not read from a file), for located errors.
struct ConfigPosition {
  std::uint32_t line = 0;
  std::uint32_t column = 0;
};
// "config.toml:line:column" (the file alone without a position).
std::string located(const std::filesystem::path& file, ConfigPosition at);

// The largest config.toml read (the recorder writes under 2 KiB).
inline constexpr std::uint64_t max_config_bytes = std::uint64_t{1} << 20;  // 1 MiB

struct RecordedFile {
  std::string name;    // as given (a preset name, a path)
  std::string path;    // absolute path when recorded (a relative one is relative to the recording)
  std::string sha256;  // of the file's bytes: 64 lower-case hex digits
  ConfigPosition name_at;
  ConfigPosition path_at;
};

// One bus of the recorded run, in channel order: its name in the mapping and the interface its frames
// name in input.log and output.log.
struct RecordedBus {
  std::string name;
  std::string interface;
};

struct RecordingOutcome {
  bool complete = false;    // the recorder stopped cleanly (END written, files closed)
  std::string start_time;   // sec.usec of tick 0 (CLOCK_REALTIME)
  std::string stop_reason;  // "signal", "duration"
  std::uint64_t ticks_run = 0;
  std::uint64_t last_tick = 0;
  std::uint64_t frames_received = 0;  // lines of input.log
  std::uint64_t frames_sent = 0;      // lines of output.log
  std::uint64_t dropped_ticks = 0;    // not recorded: the buffer was full
  std::uint64_t dropped_frames = 0;
  std::uint64_t write_errors = 0;
};

struct RecordingConfig {
  int format = recording_format_version;
  std::string hilemu_version;
  std::string git_describe;
  // `log_format`: the format of input and output (find_recording_logs); absent (candump) is not written,
  // so a candump recording's config.toml is what it always was.
  std::string log_format{candump_recording_logs.format};
  std::vector<RecordedBus> buses;  // never empty once read
  RecordedFile vehicle;
  std::string model;         // "two_track", "bicycle" (resolved)
  std::string model_option;  // --model as given ("" = the preset's)
  RecordedFile dbc;
  RecordedFile mapping;
  std::optional<RecordedFile> road;  // [road] (hilemu run --road): absent for a run without one
  // [tire_file]: the .tir file the preset's tires.tir_file resolved to (name as the preset gives it),
  // absent for tires without one: the preset's digest does not cover the file it names.
  std::optional<RecordedFile> tire_file;
  // [faults] (hilemu run --faults): the schedule as given, its copy (path "faults.toml", relative to
  // the recording) and the SHA-256 of its bytes; absent for a run without faults.
  std::optional<RecordedFile> faults;
  double step_s = 0.001;
  std::int64_t step_ns = 1'000'000;
  double speed_kmh = 0.0;
  std::optional<double> friction;
  std::string steering_mode;  // --steering-mode as given ("" = the mapping's)
  // [scenario] (hilemu run --scenario): the manoeuvre the session drove, its options as given and the
  // speed controller; "" for a run without one.
  std::string scenario;
  std::map<std::string, double, std::less<>> scenario_options;
  std::string scenario_driver;
  bool driver_override = false;
  // [scenario] between_runs_s: the pause after each run (SessionOptions::between_runs); absent in
  // recordings made before it existed, which ran without one (0).
  double between_runs_s = 0.0;
  std::uint64_t buffer_entries = 0;
  std::optional<RecordingOutcome> outcome;  // absent until the recording ends
};

// The logs of a recording (its log_format, one read_config has checked).
const RecordingLogs& recording_logs(const RecordingConfig& config);

// The configuration of a run about to be recorded: this build's version, the set-up's files with
// their SHA-256 (throws HashError when one cannot be read), the options; `interfaces` by channel
// (one per bus of the mapping).
RecordingConfig make_recording_config(const Setup& setup, const std::vector<std::string>& interfaces);

// Always in the current format (recording_format_version), also for a config read from format 1.
std::string format_config(const RecordingConfig& config);
// Throws RecordingError (`config.toml:line:column: error: ...`) for a missing file, one that is not
// a regular file or is over max_config_bytes, bad TOML, missing keys, wrong types, values out of
// range (step, speed, friction, model names), strings with NUL or control characters, bus interfaces
// the kernel would not name (1 to 15 bytes, no '/', ':' or white space, not `.` or `..`).
RecordingConfig read_config(const std::filesystem::path& file);

enum class TickRecordKind : std::uint8_t { start, dropped, skipped, timing, received, end };

struct TickRecord {
  TickRecordKind kind = TickRecordKind::received;
  std::uint64_t tick = 0;
  std::uint64_t count = 0;      // D: ticks; S: skipped ticks; R: input lines; END: finish frames
  std::uint64_t frames = 0;     // D: frames dropped
  TimingFigures timing;         // T
  can::CandumpTimestamp start;  // START
  std::int64_t step_ns = 0;     // START
};

std::string format_tick_record(const TickRecord& record);  // without the line end

struct TickRecordParse {
  std::optional<TickRecord> record;
  std::string error;
  std::size_t column = 0;  // 1-based
};
TickRecordParse parse_tick_record(std::string_view line);

// Time stamps, in a recording or a plain log, are int64 nanoseconds since 1970. The range replay
// handles is what the candump reader reads back (can/candump_log.hpp): whole seconds up to this one,
// 2262-04-11, so that every output stamp replay writes reads back too. A stamp or a simulated time
// start + tick * step beyond it is refused with a located error by the readers (ticks.log START,
// every tick of ticks.log, the last tick of a plain log); the functions below check their arithmetic
// and throw RecordingError past it, never overflow.
inline constexpr std::int64_t max_timestamp_seconds = std::numeric_limits<std::int64_t>::max() / 1'000'000'000 - 1;

// The nanoseconds of a stamp; nullopt when it is negative or past max_timestamp_seconds.
std::optional<std::int64_t> checked_nanoseconds(const can::CandumpTimestamp& stamp);
// start + tick * step in nanoseconds; nullopt when start is out of range, step is not positive, or
// the result is past max_timestamp_seconds (checked arithmetic).
std::optional<std::int64_t> simulated_time_ns(const can::CandumpTimestamp& start, std::int64_t step_ns,
                                              std::uint64_t tick);

// Simulated time of `tick` as a candump timestamp: start + tick * step, truncated to microseconds.
// Throws RecordingError when that is out of range (simulated_time_ns).
can::CandumpTimestamp tick_timestamp(const can::CandumpTimestamp& start, std::int64_t step_ns, std::uint64_t tick);
// The tick whose simulated time a timestamp of output.log is (the nearest), nullopt before start.
// Throws RecordingError for a stamp out of range or a step that is not positive.
std::optional<std::uint64_t> tick_of_timestamp(const can::CandumpTimestamp& start, std::int64_t step_ns,
                                               const can::CandumpTimestamp& stamp);
// Throws RecordingError for a stamp out of range (checked_nanoseconds).
std::int64_t to_nanoseconds(const can::CandumpTimestamp& stamp);
can::CandumpTimestamp from_nanoseconds(std::int64_t nanoseconds);  // truncated to microseconds; any value

}  // namespace hilemu::hil
