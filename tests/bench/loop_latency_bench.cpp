// Loop timing benchmarks.
//
//   loop_latency_bench [--benchmark_* flags]
//       Google Benchmark: what the loop machinery costs per tick in virtual time, what recording a
//       tick's statistics costs, and what a reader's summary() costs.
//
//   loop_latency_bench latency --ticks 60000 --interval-us 1000 [--priority 80] [--mlock] ...
//       The real thing: runs the FixedStepLoop on CLOCK_MONOTONIC for --ticks ticks, with a status
//       reader thread polling the statistics every 100 ms as the application does, then prints the
//       wake-up latency figures, one `RESULT key=value ...` line for tools/bench-latency and the
//       human summary. Configured like cyclictest (same interval, policy, priority, mlock, PM QoS)
//       so the two can be compared; see tools/bench-latency and docs/realtime.md.

#include <benchmark/benchmark.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "realtime/clock.hpp"
#include "realtime/fixed_step_loop.hpp"
#include "realtime/histogram.hpp"
#include "realtime/loop_statistics.hpp"
#include "realtime/stop_flag.hpp"
#include "realtime/tuning.hpp"

namespace {

using namespace hilemu::realtime;
using namespace std::chrono_literals;

// --- Google Benchmark part -------------------------------------------------------------------

void BM_VirtualTimeTick(benchmark::State& state) {
  // The whole per-tick path (clock reads, deadline arithmetic, callback call, statistics) with a
  // callback that does almost nothing: the overhead the loop adds to each tick.
  constexpr std::uint64_t ticks_per_run = 10'000;
  std::uint64_t sink = 0;
  for (auto _ : state) {
    VirtualClock clock;
    LoopConfig config;
    config.tick_limit = ticks_per_run;
    FixedStepLoop loop(clock, config);
    loop.run([&sink](const Tick& tick) { sink += tick.index; });
    benchmark::DoNotOptimize(sink);
  }
  // Seconds per tick, printed with an SI prefix ("8.5n" = 8.5 ns per tick).
  state.counters["time_per_tick"] = benchmark::Counter(static_cast<double>(state.iterations() * ticks_per_run),
                                                       benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_VirtualTimeTick)->Unit(benchmark::kMicrosecond);

std::vector<std::uint64_t> latency_like_values() {
  std::mt19937_64 generator(1);
  std::exponential_distribution<double> body(1.0 / 8'000.0);
  std::vector<std::uint64_t> values(4096);
  for (auto& value : values) {
    value = static_cast<std::uint64_t>(35'000.0 + body(generator));
  }
  return values;
}

void BM_HistogramRecord(benchmark::State& state) {
  const auto values = latency_like_values();
  static LogLinearHistogram histogram;  // static: 34 KiB, kept off the benchmark's stack
  std::size_t next = 0;
  for (auto _ : state) {
    histogram.record(values[next]);
    next = (next + 1) & (values.size() - 1);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_HistogramRecord);

void BM_StatisticsRecordTick(benchmark::State& state) {
  const auto values = latency_like_values();
  static LoopStatistics statistics;
  std::size_t next = 0;
  for (auto _ : state) {
    statistics.record_tick(true, Nanoseconds(values[next]), Nanoseconds(values[next] / 10));
    next = (next + 1) & (values.size() - 1);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_StatisticsRecordTick);

void BM_StatisticsSummary(benchmark::State& state) {
  // What the status-frame reader pays every 100 ms (three 4352-bucket scans).
  const auto values = latency_like_values();
  static LoopStatistics statistics;
  for (const auto value : values) {
    statistics.record_tick(true, Nanoseconds(value), Nanoseconds(value / 10));
  }
  for (auto _ : state) {
    benchmark::DoNotOptimize(statistics.summary());
  }
}
BENCHMARK(BM_StatisticsSummary)->Unit(benchmark::kMicrosecond);

void BM_MonotonicClockNow(benchmark::State& state) {
  // Two of these per tick on a live loop; kvm-clock in a VM is slower than TSC on bare metal.
  MonotonicClock clock;
  for (auto _ : state) {
    benchmark::DoNotOptimize(clock.now());
  }
}
BENCHMARK(BM_MonotonicClockNow);

// --- Native latency run ----------------------------------------------------------------------

struct LatencyRunOptions {
  std::uint64_t ticks = 60'000;
  std::uint64_t interval_us = 1000;
  int priority = 0;  // 0 = SCHED_OTHER
  bool lock_memory = false;
  std::optional<int> cpu_latency_us = 0;  // cyclictest's default is to hold /dev/cpu_dma_latency at 0
  bool no_cpu_latency = false;
  std::vector<int> cpus;
  std::optional<unsigned long> timer_slack_ns;  // cyclictest leaves the default (50 us) in place
  bool status_reader = true;
  // cyclictest, frozen for 50 ms (SIGSTOP), records one 55 ms sample and resumes at the next future
  // deadline: it skips missed cycles. skip_missed is the like-for-like policy; catch-up would count a
  // 100 ms stall as 100 late samples and inflate p99 under load.
  std::string overrun_policy = "skip";
};

int run_latency(const LatencyRunOptions& options) {
  TuningOptions tuning;
  tuning.lock_memory = options.lock_memory;
  if (options.priority > 0) {
    tuning.fifo_priority = options.priority;
  }
  tuning.cpus = options.cpus;
  tuning.timer_slack_ns = options.timer_slack_ns;
  if (!options.no_cpu_latency) {
    tuning.cpu_latency_us = options.cpu_latency_us;
  }
  const TuningReport report = apply_tuning(tuning);
  for (const auto& result : report.results) {
    std::fprintf(stderr, "%s: %s\n", result.applied ? "tuning" : "warning", result.message.c_str());
  }

  MonotonicClock clock;
  LoopConfig config;
  config.step = std::chrono::microseconds(options.interval_us);
  config.tick_limit = options.ticks;
  config.overrun_policy = options.overrun_policy == "skip"      ? OverrunPolicy::skip_missed()
                          : options.overrun_policy == "default" ? OverrunPolicy{}
                                                                : OverrunPolicy::catch_up_always();
  FixedStepLoop loop(clock, config);
  StopOnSignals signals(loop.stop_flag());

  std::atomic<bool> done{false};
  std::atomic<std::uint64_t> status_reads{0};
  std::thread status_reader;
  if (options.status_reader) {
    status_reader = std::thread([&] {
      while (!done.load()) {
        benchmark::DoNotOptimize(loop.statistics().summary());
        status_reads.fetch_add(1);
        std::this_thread::sleep_for(100ms);
      }
    });
  }

  std::uint64_t work = 0;
  const LoopResult result = loop.run([&work](const Tick& tick) { work += tick.index; });
  done.store(true);
  if (status_reader.joinable()) {
    status_reader.join();
  }
  benchmark::DoNotOptimize(work);

  const TimingSummary summary = loop.statistics().summary();
  const auto& latency = summary.wake_latency;
  std::printf(
      "RESULT tool=ours ticks=%llu wakeups=%llu min_ns=%llu p50_ns=%llu p90_ns=%llu p99_ns=%llu p999_ns=%llu "
      "max_ns=%llu "
      "mean_ns=%.0f overruns=%llu skipped=%llu start_p99_ns=%llu start_max_ns=%llu compute_p99_ns=%llu "
      "compute_max_ns=%llu status_reads=%llu stopped_early=%d all_tuning_applied=%d\n",
      static_cast<unsigned long long>(summary.ticks), static_cast<unsigned long long>(latency.count),
      static_cast<unsigned long long>(latency.min), static_cast<unsigned long long>(latency.p50),
      static_cast<unsigned long long>(latency.p90), static_cast<unsigned long long>(latency.p99),
      static_cast<unsigned long long>(latency.p999), static_cast<unsigned long long>(latency.max), latency.mean,
      static_cast<unsigned long long>(summary.overruns), static_cast<unsigned long long>(summary.skipped_ticks),
      static_cast<unsigned long long>(summary.start_latency.p99),
      static_cast<unsigned long long>(summary.start_latency.max),
      static_cast<unsigned long long>(summary.compute_time.p99),
      static_cast<unsigned long long>(summary.compute_time.max), static_cast<unsigned long long>(status_reads.load()),
      result.reason == StopReason::stop_requested ? 1 : 0, report.all_applied() ? 1 : 0);
  std::printf("%s", format_timing_summary(summary).c_str());
  return result.reason == StopReason::tick_limit_reached ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "latency") == 0) {
    CLI::App app{"Native wake-up latency of the fixed-step loop on CLOCK_MONOTONIC"};
    LatencyRunOptions options;
    app.add_option("--ticks", options.ticks, "ticks to run (60000 = 60 s at 1 kHz)")->check(CLI::PositiveNumber);
    app.add_option("--interval-us", options.interval_us, "step in microseconds")->check(CLI::PositiveNumber);
    app.add_option("--priority", options.priority, "SCHED_FIFO priority 1..99; 0 = SCHED_OTHER")
        ->check(CLI::Range(0, 99));
    app.add_flag("--mlock", options.lock_memory, "mlockall(MCL_CURRENT|MCL_FUTURE)");
    app.add_option("--cpu-latency-us", options.cpu_latency_us, "hold /dev/cpu_dma_latency at this value (default 0)");
    app.add_flag("--no-cpu-latency", options.no_cpu_latency, "do not touch /dev/cpu_dma_latency");
    app.add_option("--cpu", options.cpus, "pin the loop thread to these CPUs");
    app.add_option("--timer-slack-ns", options.timer_slack_ns, "set the loop thread's timer slack (>= 1)");
    app.add_flag("!--no-status-reader", options.status_reader, "no 100 ms statistics reader thread");
    app.add_option("--overrun-policy", options.overrun_policy,
                   "skip (like cyclictest, the default here), default (the loop's: catch up to 10), catch-up (always)")
        ->check(CLI::IsMember({"catch-up", "default", "skip"}));
    try {
      app.parse(argc - 1, argv + 1);
    } catch (const CLI::ParseError& error) {
      return app.exit(error);
    }
    return run_latency(options);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) {
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
