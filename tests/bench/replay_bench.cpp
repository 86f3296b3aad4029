// Replay speed: the shipped 60 s drive (tests/hilemu/data/drive_60s.log, 18001 input frames) at
// 1 ms steps, as `hilemu replay LOG --out OUT` does it, printed as real-time factor (simulated
// seconds per wall-clock second; goal >= 500x, docs/replay.md).
//
//   BM_ReplayShippedDrive        the whole replay: read and check the log, run 60 000 ticks,
//                                format the output log (in memory; the file write is not included)
//   BM_ReplayTicksOnly           the ticks with the walk's read of the log (its first pass done before), for the split
//   BM_ReadShippedDrive          reading and checking the log alone
//   BM_FormatOutputLog           formatting the 36 597 output lines alone

#include <benchmark/benchmark.h>

#include <filesystem>

#include "hil/replay/replay.hpp"
#include "hil/replay/replay_input.hpp"
#include "hil/session_setup.hpp"

namespace {

using namespace hilemu::hil;

const std::filesystem::path& drive_log() {
  static const std::filesystem::path path =
      std::filesystem::path(HILEMU_SOURCE_DIR) / "tests/hilemu/data/drive_60s.log";
  return path;
}

const Setup& shipped_setup() {
  static const Setup setup = load_setup({});
  return setup;
}

constexpr std::int64_t step_ns = 1'000'000;

void report_real_time_factor(benchmark::State& state, const ReplayInput& input) {
  const double simulated = static_cast<double>(input.last_tick + 1) * static_cast<double>(step_ns) * 1e-9;
  state.counters["simulated_s"] = simulated;
  // Per iteration: simulated seconds / wall-clock seconds of one replay.
  state.counters["real_time_factor"] =
      benchmark::Counter(simulated * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["ticks_per_s"] = benchmark::Counter(
      static_cast<double>(input.last_tick + 1) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_ReplayShippedDrive(benchmark::State& state) {
  const Setup& setup = shipped_setup();
  ReplayInput last;
  for (auto _ : state) {
    auto session = setup.make_session();
    ReplayInput input = read_plain_log(drive_log(), *setup.database, step_ns, {});
    const ReplayRun run = run_replay(*session, input);
    std::string text = format_output_log(run.outputs, input.start, step_ns, input.interfaces);
    benchmark::DoNotOptimize(text.data());
    last = std::move(input);
  }
  report_real_time_factor(state, last);
}
BENCHMARK(BM_ReplayShippedDrive)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ReplayTicksOnly(benchmark::State& state) {
  const Setup& setup = shipped_setup();
  const ReplayInput input = read_plain_log(drive_log(), *setup.database, step_ns, {});
  for (auto _ : state) {
    auto session = setup.make_session();
    const ReplayRun run = run_replay(*session, input);
    benchmark::DoNotOptimize(run.outputs.data());
  }
  report_real_time_factor(state, input);
}
BENCHMARK(BM_ReplayTicksOnly)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ReadShippedDrive(benchmark::State& state) {
  const Setup& setup = shipped_setup();
  for (auto _ : state) {
    const ReplayInput input = read_plain_log(drive_log(), *setup.database, step_ns, {});
    benchmark::DoNotOptimize(input.frame_count);
  }
}
BENCHMARK(BM_ReadShippedDrive)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FormatOutputLog(benchmark::State& state) {
  const Setup& setup = shipped_setup();
  const ReplayInput input = read_plain_log(drive_log(), *setup.database, step_ns, {});
  auto session = setup.make_session();
  const ReplayRun run = run_replay(*session, input);
  for (auto _ : state) {
    std::string text = format_output_log(run.outputs, input.start, step_ns, input.interfaces);
    benchmark::DoNotOptimize(text.data());
  }
  state.counters["lines"] = static_cast<double>(run.outputs.size());
}
BENCHMARK(BM_FormatOutputLog)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
