// libFuzzer target: the replay's tick computation (hil/replay/recording.hpp, replay_input.hpp).
//
// The first 40 bytes: a start stamp, a step, a tick and a stamp, all arbitrary. The simulated time
// start + tick * step must be computed without overflow: where simulated_time_ns gives it,
// tick_timestamp gives the same stamp and tick_of_timestamp finds the tick back (for steps of 2 us
// and more: the stamps are truncated to microseconds); where it does not, tick_timestamp throws a
// RecordingError. tick_of_timestamp of any stamp gives a tick or throws a RecordingError.
//
// The rest: a plain candump log, replayed as `hilemu replay LOG --out FILE` does (the shipped set-up,
// a step of 1 or 10 ms, strict or lenient, the documented --max-duration default): read, run through
// a fresh session in virtual time, every output written as a candump line stamped start + tick * step
// and kept nowhere, so memory follows the input (tools/fuzz runs this with -rss_limit_mb=2048
// -timeout=10). Under ASan + UBSan a tick costs 0.1 to 1 ms (the model's Runge-Kutta steps; 1 us in
// the release build), so the full default span (3.6e6 ticks at 1 ms, a few seconds in the release
// build) would take an hour: the run is cut after run_ticks ticks, and the stamp of the last tick
// the read accepted is written on its own. The read itself, where the span limit and the time range
// are enforced, is never cut. Reading may refuse the log
// (a hilemu::Error); once read, the run and the writing of every output stamp must not fail. A
// crash, undefined behaviour, a timeout, an out-of-memory or any other exception is a finding.

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>

#include "can/frame_log.hpp"
#include "can/frame_log_formats.hpp"
#include "common/error.hpp"
#include "hil/replay/recording.hpp"
#include "hil/replay/replay.hpp"
#include "hil/replay/replay_input.hpp"
#include "hil/session_setup.hpp"

using namespace hilemu;

namespace {

template <typename T>
T take(const std::uint8_t*& data) {
  T value;
  std::memcpy(&value, data, sizeof value);
  data += sizeof value;
  return value;
}

void check_arithmetic(const std::uint8_t* data) {
  can::CandumpTimestamp start{take<std::int64_t>(data), take<std::uint32_t>(data) % 1'000'000};
  const auto step_ns = take<std::int64_t>(data);
  const auto tick = take<std::uint64_t>(data);
  can::CandumpTimestamp stamp{take<std::int64_t>(data), take<std::uint32_t>(data) % 1'000'000};
  // Small values too (where the time stamps are real), not only the random 64-bit ones.
  if (start.seconds < 0 && start.seconds > -(std::int64_t{1} << 40)) start.seconds = -start.seconds;
  if (stamp.seconds < 0 && stamp.seconds > -(std::int64_t{1} << 40))
    stamp.seconds = start.seconds + (-stamp.seconds % 100);
  const std::optional<std::int64_t> time = hil::simulated_time_ns(start, step_ns, tick);
  if (time) {
    const can::CandumpTimestamp at = hil::tick_timestamp(start, step_ns, tick);
    if (at != hil::from_nanoseconds(*time) || hil::to_nanoseconds(at) > *time) __builtin_trap();
    if (step_ns >= 2000 && hil::tick_of_timestamp(start, step_ns, at) != tick) __builtin_trap();
  } else {
    try {
      (void)hil::tick_timestamp(start, step_ns, tick);
      __builtin_trap();
    } catch (const hil::RecordingError&) {
    }
  }
  try {
    const std::optional<std::uint64_t> found = hil::tick_of_timestamp(start, step_ns, stamp);
    if (found && stamp < start) __builtin_trap();
  } catch (const hil::RecordingError&) {
  }
}

constexpr std::uint64_t run_ticks = 1000;  // up to 1 s under ASan + UBSan (10 ms: the model's substeps)

struct Fixture {
  std::filesystem::path log;
  std::array<hil::Setup, 2> setups;  // steps of 1 ms and 10 ms
};

Fixture& fixture() {
  static Fixture made = [] {
    hil::SetupOptions fine;
    hil::SetupOptions coarse;
    coarse.step = 0.01;
    // One file per fuzzing process (libFuzzer's -jobs run several in the same directory).
    return Fixture{std::filesystem::temp_directory_path() / ("hilemu-fuzz-replay-" + std::to_string(getpid()) + ".log"),
                   {hil::load_setup(fine), hil::load_setup(coarse)}};
  }();
  return made;
}

void replay(std::uint8_t flags, std::string_view log) {
  Fixture& fixed = fixture();
  {
    std::ofstream out(fixed.log, std::ios::binary | std::ios::trunc);
    out.write(log.data(), static_cast<std::streamsize>(log.size()));
  }
  const hil::Setup& setup = fixed.setups[flags & 1];
  hil::ReplayReadOptions options;
  options.lenient = (flags & 2) != 0;
  options.accept_invalid_frames = (flags & 4) != 0;
  if (flags & 8) options.tick_count = flags >> 4;  // --duration: up to 15 ticks
  const std::unique_ptr<hil::Session> session = setup.make_session();
  const std::int64_t step_ns = session->step().count();
  hil::ReplayInput input;
  try {
    input = hil::read_plain_log(fixed.log, *setup.database, step_ns, options);
  } catch (const Error&) {
    return;
  }
  std::ostringstream text;
  const auto writer = can::open_frame_log_writer(text, "output log", "candump");
  hil::write_output_record(*writer, {input.last_tick, {}, 0, true, 0}, input.start, step_ns, input.interfaces);
  input.last_tick = std::min(input.last_tick, run_ticks);  // the walk reaches no tick beyond it
  (void)hil::run_replay(*session, input, [&](const hil::OutputRecord& output) {
    hil::write_output_record(*writer, output, input.start, step_ns, input.interfaces);
    if (text.tellp() > 1 << 16) text.str({});
  });
  writer->close();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  constexpr std::size_t arithmetic_bytes = 40;
  if (size < arithmetic_bytes + 1) return 0;
  check_arithmetic(data);
  replay(data[arithmetic_bytes],
         std::string_view(reinterpret_cast<const char*>(data) + arithmetic_bytes + 1, size - arithmetic_bytes - 1));
  return 0;
}
