// The application core's cost and the end-to-end latency of the live loop.
//
//   session_bench [--benchmark_* flags]
//       Google Benchmark: per-tick cost of the deterministic core (Session::tick: checks and decode
//       of the received frames, fail-safe, model step, encode with counter and CRC of the frames
//       due), of its parts, and of the model step alone for comparison.
//
//       BM_SessionTickWithScenario/NAME: the same with scenario NAME's built-in driver (hilemu run
//       --scenario), one per scenario of `hilemu scenario --list` (docs/manoeuvres.md, "Cost per tick").
//
//   session_bench ticks [NAME] [--ticks 100000]
//       Runs the session (driving NAME, or over CAN) for instruction counts under callgrind.
//
//   session_bench tick-cpu [NAME] [--between-runs S]
//       The CPU time of each tick of scenario NAME (default fmvss126 with the ESC stand-in) on the
//       calling thread, ticks back to back: median, p99, p99.99, the worst and the ten dearest, and
//       the ticks that begin a run (median, worst). With --between-runs 0 the analysis of each run is
//       inside the tick that ends it.
//
//   session_bench latency [--ticks 20000] [--cycle tick|dbc] [--priority 80] [--mlock]
//       End-to-end latency, natively, without CAN: the real LiveRunner loop on CLOCK_MONOTONIC with
//       the real Session, on an in-process bus. A peer thread injects DRIVER_STEERING frames at
//       random moments (each with a new angle, stamped when handed to the bus); the time until the
//       first STEERING_ANGLE_SENSOR frame showing that angle leaves send() is the latency.
//       --cycle tick sends STEERING_ANGLE_SENSOR every tick (the pipeline: at most one tick plus the
//       send); --cycle dbc keeps its GenMsgCycleTime of 10 ms (adds the wait for the next slot).
//       Not included: the kernel and wire time of the frame on a real bus, the I/O thread's wake-up
//       and recvmmsg() (SocketCAN is absent on this build machine); see docs/realtime.md.
//
//   session_bench realtime-scenario [--scenario fmvss126] [--option NAME=VALUE ...] [--between-runs S] [--priority 80]
//   [--mlock]
//       A whole scenario live in real time, natively, without CAN: the real LiveRunner on
//       CLOCK_MONOTONIC with the real Session and its scenario (default: the FMVSS 126 series with the
//       in-process ESC stand-in, esc=1), on a silent in-process bus, until the scenario ends. Prints
//       the exit summary of `hilemu run` (timing: wake-up latency, compute time, overruns; the
//       scenario's verdict): real-time behaviour where the VM can only show lock-step.

#include <benchmark/benchmark.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include <boost/lockfree/spsc_queue.hpp>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <unistd.h>

#include "emulator/manoeuvres/scenarios.hpp"
#include "emulator/parameter_loader.hpp"
#include "tests/hilemu/core_support.hpp"
#include "tests/hilemu/silent_bus.hpp"
#include "hil/faults/fault_schedule.hpp"
#include "hil/live/live_runner.hpp"
#include "hil/live/run_summary.hpp"
#include "hil/session_setup.hpp"

namespace {

using namespace hilemu;
using namespace hilemu::hil;
using hilemu::hil::testing::input_frame;
using hilemu::hil::testing::SilentBus;

std::int64_t monotonic_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// --- Google Benchmark part ---------------------------------------------------------------------

// A 10 ms cycle of traffic as a bench sees it: steering and pedals every 10 ticks.
std::vector<std::vector<can::TimedFrame>> traffic(std::size_t cycles) {
  std::vector<std::vector<can::TimedFrame>> ticks(cycles * 10);
  for (std::size_t cycle = 0; cycle < cycles; ++cycle) {
    const double angle = 30.0 * std::sin(static_cast<double>(cycle) * 0.05);
    ticks[cycle * 10].push_back({input_frame("DRIVER_STEERING", {{"SteeringWheelAngleCommand", angle}}, cycle), {}});
    ticks[cycle * 10].push_back(
        {input_frame("DRIVER_PEDALS", {{"AcceleratorPedal", 15.0}, {"GearRequest", 3}}, cycle), {}});
  }
  return ticks;
}

std::vector<std::vector<can::TimedFrame>> no_traffic() { return std::vector<std::vector<can::TimedFrame>>(10); }

void BM_SessionTick(benchmark::State& state) {
  // The whole deterministic core per tick, averaged over the shipped schedule: 2 frames received
  // and 6.1 frames encoded per 10 ticks (the status frame every 100), one model step per tick.
  const auto schedule = traffic(1000);
  auto session = testing::make_session(60.0 / 3.6);
  std::uint64_t tick = 0;
  std::size_t sent = 0;
  for (auto _ : state) {
    const auto frames = session->tick(tick, schedule[tick % schedule.size()]);
    sent += frames.size();
    ++tick;
  }
  state.counters["frames_sent_per_tick"] = static_cast<double>(sent) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_SessionTick);

// A session driving scenario `name` (hilemu run --scenario NAME), or driven over CAN for "".
struct ScenarioBench {
  // The traffic each run really receives: over CAN, the driver's frames (BM_SessionTick's); with a
  // scenario, none, since its driver is built in (the bus carries no driver; an ECU's requests would
  // come on top in either run alike).
  explicit ScenarioBench(const std::string& name) : schedule(name.empty() ? traffic(1000) : no_traffic()) {
    if (name.empty()) {
      make = [] { return testing::make_session(60.0 / 3.6); };
    } else {
      SetupOptions options;
      options.scenario = name;
      setup.emplace(load_setup(options));
      make = [this] { return setup->make_session(); };
    }
    session = make();
  }
  // One tick with the run's bus traffic. Returns false when the manoeuvre has ended and the session must be made again.
  bool tick() {
    benchmark::DoNotOptimize(session->tick(index, schedule[index % schedule.size()]));
    ++index;
    return !session->manoeuvre_finished();
  }
  void restart() {
    session = make();
    index = 0;
  }

  std::vector<std::vector<can::TimedFrame>> schedule;
  std::optional<Setup> setup;
  std::function<std::unique_ptr<Session>()> make;
  std::unique_ptr<Session> session;
  std::uint64_t index = 0;
};

void BM_SessionTickWithScenario(benchmark::State& state, const std::string& name) {
  // hilemu run --scenario (issue 11, acceptance 4): the same core per tick with the built-in driver
  // of a manoeuvre as a stage before the model step (path follower, speed controller) instead of the
  // driver's frames to check and decode. Compare with BM_SessionTick: the driver-over-CAN run.
  // When the manoeuvre ends the session starts again (untimed), so the average covers all its phases.
  std::optional<ScenarioBench> made;
  try {
    made.emplace(name);
  } catch (const SetupError& error) {  // a scenario that does not run live (yet)
    state.SkipWithError(error.what());
    return;
  }
  ScenarioBench& bench = *made;
  for (auto _ : state) {
    if (!bench.tick()) {
      state.PauseTiming();
      bench.restart();
      state.ResumeTiming();
    }
  }
  state.SetLabel(name);
}

// Twenty faults of every kind, all acting on this traffic (the schedule FaultSchedule.TwentyActiveFaults... checks).
std::shared_ptr<const faults::FaultSchedule> twenty_faults() {
  const std::string path = std::string(HILEMU_SOURCE_DIR) + "/tests/hilemu/data/every_fault_kind.toml";
  std::ifstream file(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (text.empty()) throw std::runtime_error("cannot read " + path);
  const faults::FaultContext context{testing::vehicle_mapping(), testing::vehicle_database(),
                                     std::chrono::milliseconds(1)};
  return std::make_shared<const faults::FaultSchedule>(faults::parse_fault_schedule(text, path, context));
}

void BM_SessionTickFaultCost(benchmark::State& state) {
  // BM_SessionTick's traffic through two sessions, one with twenty active faults (every kind) and
  // one without, in alternating batches of 100 ticks so that both see the same machine: the ratio
  // counter is the cost per tick with faults over without (docs/faults.md). Two of the faults ignore
  // the driver's frames, so the faulted car coasts on fail-safe inputs: the ratio holds that
  // different work too (and showed the subnormal slow-down, emulator/flush_subnormals.hpp).
  const auto schedule = traffic(1000);
  static const auto parameters = emulator::load_preset("semar_t");
  SessionOptions options;
  options.initial_speed = 60.0 / 3.6;
  Session plain(testing::vehicle_database(), testing::vehicle_mapping(), emulator::Vehicle(parameters, 0.001), options);
  options.faults = twenty_faults();
  Session faulted(testing::vehicle_database(), testing::vehicle_mapping(), emulator::Vehicle(parameters, 0.001),
                  options);
  std::uint64_t tick = 0;
  double without = 0.0;
  double with = 0.0;
  // Thread CPU time: what the ticks cost, not what other processes take meanwhile.
  const auto cpu_ns = [] {
    timespec now{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
    return static_cast<double>(now.tv_sec) * 1e9 + static_cast<double>(now.tv_nsec);
  };
  const auto batch = [&](Session& session, std::uint64_t first) {
    const double begin = cpu_ns();
    for (std::uint64_t index = first; index < first + 100; ++index) {
      benchmark::DoNotOptimize(session.tick(index, schedule[index % schedule.size()]));
    }
    return cpu_ns() - begin;
  };
  for (auto _ : state) {
    without += batch(plain, tick);
    with += batch(faulted, tick);
    tick += 100;
    state.SetIterationTime((without + with) * 1e-9 / static_cast<double>(tick / 100));
  }
  const double ticks = static_cast<double>(tick);
  state.counters["ns_per_tick_without_faults"] = without / ticks;
  state.counters["ns_per_tick_with_20_faults"] = with / ticks;
  state.counters["ratio"] = with / without;
}
BENCHMARK(BM_SessionTickFaultCost)->UseManualTime()->MinTime(2.0);

// One benchmark per scenario of `hilemu scenario --list`.
[[maybe_unused]] const bool scenario_benchmarks_registered = [] {
  for (const auto& definition : emulator::manoeuvres::scenario_catalogue()) {
    benchmark::RegisterBenchmark(("BM_SessionTickWithScenario/" + definition.name).c_str(), BM_SessionTickWithScenario,
                                 definition.name);
  }
  return true;
}();

void BM_SessionTickWithRoad(benchmark::State& state) {
  // hilemu run --road without a scenario (docs/road.md, Live): the BM_SessionTick traffic, the road
  // looked up under the wheels before every model step (Arg 1: the shipped checkerboard, 21
  // breakpoints per path) or not (Arg 0: the same set-up without --road).
  const auto schedule = traffic(1000);
  SetupOptions options;
  options.speed_kmh = 60.0;
  if (state.range(0) == 1) options.road = "checkerboard";
  const Setup setup = load_setup(options);
  auto session = setup.make_session();
  std::uint64_t tick = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(session->tick(tick, schedule[tick % schedule.size()]));
    ++tick;
  }
  state.SetLabel(options.road.empty() ? "no road" : options.road);
}
BENCHMARK(BM_SessionTickWithRoad)->Arg(0)->Arg(1);

void BM_ModelStepOnly(benchmark::State& state) {
  // For comparison: the same vehicle's step() and outputs() without any CAN work.
  emulator::Vehicle vehicle(emulator::load_preset("semar_t"), 0.001);
  vehicle.reset(60.0 / 3.6);
  emulator::VehicleInputs inputs;
  inputs.accelerator_pedal = 0.15;
  for (auto _ : state) {
    vehicle.step(inputs);
    benchmark::DoNotOptimize(vehicle.outputs().yaw_rate);
  }
}
BENCHMARK(BM_ModelStepOnly);

void BM_InputCheckAndDecode(benchmark::State& state) {
  // One received DRIVER_STEERING frame: id lookup, length, CRC, alive counter, decode, convert.
  const auto& mapping = testing::vehicle_mapping();
  InputMonitor monitor(testing::vehicle_database(), mapping, std::chrono::milliseconds(1));
  std::vector<can::TimedFrame> frames;
  for (std::uint64_t counter = 0; counter < 16; ++counter) {
    frames.push_back({input_frame("DRIVER_STEERING", {{"SteeringWheelAngleCommand", 10.0}}, counter), {}});
  }
  std::uint64_t tick = 0;
  for (auto _ : state) {
    monitor.receive(frames[tick % 16], tick, nullptr);
    ++tick;
  }
  if (monitor.statistics().applied != static_cast<std::uint64_t>(state.iterations()))
    state.SkipWithError("frames refused");
}
BENCHMARK(BM_InputCheckAndDecode);

void BM_OutputEncodeAllDue(benchmark::State& state) {
  // The six 10 ms messages in one go (values, conversion, saturation check, counter, CRC).
  const auto& mapping = testing::vehicle_mapping();
  std::vector<std::string> warnings;
  OutputScheduler scheduler(mapping, std::chrono::milliseconds(1), warnings);
  emulator::Vehicle vehicle(emulator::load_preset("semar_t"), 0.001);
  vehicle.reset(20.0);
  vehicle.step({});
  StatusValues status;
  status.input_timed_out.assign(mapping.inputs.size(), 0);
  status.input_in_fail_safe.assign(mapping.inputs.size(), 0);
  const SourceContext context{vehicle.outputs(), status, mapping.standstill_speed};
  std::vector<can::TimedFrame> frames;
  frames.reserve(16);
  for (auto _ : state) {
    frames.clear();
    scheduler.emit_due(10, 19, context, frames, nullptr);
    benchmark::DoNotOptimize(frames.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(frames.size()));
}
BENCHMARK(BM_OutputEncodeAllDue);

void BM_SendSyscallStandIn(benchmark::State& state) {
  // NOT a CAN send: this machine has no SocketCAN. A 72-byte datagram on an AF_UNIX socket pair
  // stands in for the syscall a SocketCAN write() costs (canfd_frame is 72 bytes); the real CAN
  // path (can_raw, qdisc, driver) is longer. Shown only to size what "plus the send" adds.
  int pair[2];
  if (::socketpair(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK, 0, pair) != 0) {
    state.SkipWithError("socketpair failed");
    return;
  }
  char buffer[72] = {};
  char sink[72];
  for (auto _ : state) {
    // send + the peer's recv (pausing the timer around recv would cost more than both): an upper
    // bound of the send alone.
    if (::send(pair[0], buffer, sizeof buffer, 0) != static_cast<ssize_t>(sizeof buffer)) state.SkipWithError("send");
    if (::recv(pair[1], sink, sizeof sink, 0) < 0) state.SkipWithError("recv");
  }
  ::close(pair[0]);
  ::close(pair[1]);
}
BENCHMARK(BM_SendSyscallStandIn);  // send + recv pair

// --- End-to-end latency through the live loop ----------------------------------------------------

// The bus substitute: frames in through a lock-free queue (as SocketCanBus's receive queue),
// out through send(), which stamps the STEERING_ANGLE_SENSOR frames it is given.
class InProcessBus final : public BusPort {
 public:
  explicit InProcessBus(std::size_t expected_sends) { sends_.reserve(expected_sends); }

  bool inject(const Frame& frame) {
    return incoming_.push(can::TimedFrame{.frame = frame, .monotonic_time = std::chrono::nanoseconds(monotonic_ns())});
  }

  std::size_t receive(std::span<can::TimedFrame> frames) noexcept override {
    return incoming_.pop(frames.data(), frames.size());
  }
  can_io::SendStatus send(const Frame& frame) noexcept override {
    if (frame.id == 0x220 && sends_.size() < sends_.capacity()) {
      const auto raw = static_cast<std::int16_t>(frame.data[2] | (frame.data[3] << 8));
      sends_.push_back({monotonic_ns(), raw});
    }
    return can_io::SendStatus::sent;
  }
  bool poll_event(can_io::BusEvent&) noexcept override { return false; }

  struct Sent {
    std::int64_t time;
    std::int16_t raw_angle;
  };
  const std::vector<Sent>& sends() const { return sends_; }

 private:
  boost::lockfree::spsc_queue<can::TimedFrame> incoming_{4096};
  std::vector<Sent> sends_;
};

struct LatencyOptions {
  std::uint64_t ticks = 20000;
  std::string cycle = "tick";
  int priority = 0;
  bool mlock = false;
};

SignalMapping mapping_for(const std::string& cycle) {
  std::ifstream file(testing::source_path("dbc/hilemu_vehicle.mapping.toml"));
  std::stringstream text;
  text << file.rdbuf();
  std::string mapping = text.str();
  if (cycle == "tick") {
    const std::string from = "[outputs.STEERING_ANGLE_SENSOR]\nphase_ms = 2";
    mapping.replace(mapping.find(from), from.size(), "[outputs.STEERING_ANGLE_SENSOR]\ncycle_ms = 1\nphase_ms = 0");
  }
  auto result = parse_mapping(mapping, "bench.mapping.toml", testing::vehicle_database());
  if (!result.ok()) throw std::runtime_error(result.errors.front());
  return std::move(*result.mapping);
}

int run_latency(const LatencyOptions& options) {
  const SignalMapping mapping = mapping_for(options.cycle);
  auto session = testing::make_session(30.0 / 3.6, 0.001, nullptr, &mapping);
  LiveOptions live;
  live.tick_limit = options.ticks;
  live.tuning.lock_memory = options.mlock;
  if (options.priority > 0) live.tuning.fifo_priority = options.priority;
  live.tuning.timer_slack_ns = 1;
  auto logger = spdlog::default_logger();
  logger->set_level(spdlog::level::warn);
  LiveRunner runner(*session, live, logger);
  InProcessBus bus(options.ticks + 16);

  // The peer: a frame every 3..11 ms at a random phase of the 1 ms grid, a new angle each time
  // (raw 0.1 deg steps, -100..+100 deg), so that each frame is recognisable in the output.
  struct Injection {
    std::int64_t time;
    std::int16_t raw_angle;
  };
  std::vector<Injection> injections;
  injections.reserve(options.ticks);
  std::atomic<bool> done{false};
  std::thread peer([&] {
    std::mt19937 random(7);
    std::uniform_int_distribution<int> gap_us(3000, 11000);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    for (std::uint64_t counter = 0; !done; ++counter) {
      const auto raw = static_cast<std::int16_t>(static_cast<int>(counter % 2001) - 1000);
      const Frame frame = input_frame("DRIVER_STEERING", {{"SteeringWheelAngleCommand", raw * 0.1}}, counter);
      const std::int64_t before = monotonic_ns();
      if (bus.inject(frame)) injections.push_back({before, raw});
      std::this_thread::sleep_for(std::chrono::microseconds(gap_us(random)));
    }
  });
  const LiveResult result = runner.run(bus);
  done = true;
  peer.join();

  // For each injection, the first STEERING_ANGLE_SENSOR frame after it that shows its angle. With a
  // 10 ms output cycle and a frame every 3..11 ms, some commands are replaced before their slot:
  // they are never reflected (counted as superseded, not as latency).
  std::vector<std::int64_t> latencies;
  std::size_t superseded = 0;
  std::size_t search_from = 0;
  const auto& sends = bus.sends();
  for (std::size_t number = 0; number < injections.size(); ++number) {
    const Injection& injection = injections[number];
    while (search_from < sends.size() && sends[search_from].time < injection.time) ++search_from;
    for (std::size_t index = search_from; index < sends.size(); ++index) {
      if (sends[index].raw_angle == injection.raw_angle) {
        latencies.push_back(sends[index].time - injection.time);
        break;
      }
      // Showing the angle of a later command (injected before this frame was sent): superseded.
      bool later = false;
      for (std::size_t next = number + 1; next < injections.size() && next <= number + 64; ++next) {
        if (injections[next].time > sends[index].time) break;
        if (sends[index].raw_angle == injections[next].raw_angle) later = true;
      }
      if (later) {
        ++superseded;
        break;
      }
    }
  }
  if (latencies.empty()) {
    std::fprintf(stderr, "no injection was seen in the output\n");
    return 1;
  }
  std::vector<std::int64_t> sorted = latencies;
  std::sort(sorted.begin(), sorted.end());
  const auto at = [&sorted](double quantile) {
    const auto rank = static_cast<std::size_t>(std::ceil(quantile * static_cast<double>(sorted.size())));
    return static_cast<double>(sorted[std::min(sorted.size() - 1, rank == 0 ? 0 : rank - 1)]) / 1000.0;
  };
  const double step_us = 1000.0;
  const double cycle_us = options.cycle == "tick" ? step_us : 10000.0;
  const auto within = std::count_if(sorted.begin(), sorted.end(), [&](std::int64_t value) {
    return static_cast<double>(value) / 1000.0 <= cycle_us + (options.cycle == "tick" ? 0.0 : step_us);
  });
  std::printf(
      "end-to-end latency, steering frame handed to the bus -> first STEERING_ANGLE_SENSOR frame out of send()\n");
  std::printf(
      "  output cycle: %s; %zu injections over %llu ticks of 1 ms (%llu overruns, %llu skipped), priority %d%s\n",
      options.cycle == "tick" ? "every tick" : "GenMsgCycleTime 10 ms", latencies.size(),
      static_cast<unsigned long long>(result.loop.ticks_run), static_cast<unsigned long long>(result.timing.overruns),
      static_cast<unsigned long long>(result.timing.skipped_ticks), options.priority,
      options.mlock ? ", mlockall" : "");
  if (superseded > 0)
    std::printf("  %zu commands were replaced by the next before their output slot (not counted)\n", superseded);
  std::printf("  latency us: min %.1f p50 %.1f p90 %.1f p99 %.1f p99.9 %.1f max %.1f\n", at(0.0), at(0.5), at(0.9),
              at(0.99), at(0.999), at(1.0));
  std::printf("  within %s: %.2f %% of injections\n",
              options.cycle == "tick" ? "one tick (1000 us)" : "one cycle + one tick (11000 us)",
              100.0 * static_cast<double>(within) / static_cast<double>(sorted.size()));
  std::printf("  loop: wake-up latency us p50 %.1f p99 %.1f max %.1f; compute time us p50 %.1f p99 %.1f max %.1f\n",
              static_cast<double>(result.timing.wake_latency.p50) / 1000.0,
              static_cast<double>(result.timing.wake_latency.p99) / 1000.0,
              static_cast<double>(result.timing.wake_latency.max) / 1000.0,
              static_cast<double>(result.timing.compute_time.p50) / 1000.0,
              static_cast<double>(result.timing.compute_time.p99) / 1000.0,
              static_cast<double>(result.timing.compute_time.max) / 1000.0);
  std::printf("RESULT cycle=%s injections=%zu p50_us=%.1f p99_us=%.1f max_us=%.1f within_percent=%.2f\n",
              options.cycle.c_str(), latencies.size(), at(0.5), at(0.99), at(1.0),
              100.0 * static_cast<double>(within) / static_cast<double>(sorted.size()));
  return 0;
}

struct RealtimeScenarioOptions {
  std::string scenario = "fmvss126";
  std::vector<std::string> options;  // none given: esc=1 for fmvss126 (the in-process ESC stand-in)
  double between_runs = default_between_runs;
  int priority = 0;
  bool mlock = false;
};

int run_realtime_scenario(const RealtimeScenarioOptions& options) {
  SetupOptions setup_options;
  setup_options.scenario = options.scenario;
  setup_options.between_runs = options.between_runs;
  std::vector<std::string> given = options.options;
  if (given.empty() && options.scenario == "fmvss126") given.emplace_back("esc=1");
  for (const std::string& option : given) {
    const auto equals = option.find('=');
    if (equals == std::string::npos) throw std::runtime_error("--option " + option + ": NAME=VALUE expected");
    setup_options.scenario_options[option.substr(0, equals)] = std::stod(option.substr(equals + 1));
  }
  std::optional<Setup> loaded;
  try {
    loaded.emplace(load_setup(setup_options));
  } catch (const SetupError& error) {
    std::fprintf(stderr, "session_bench realtime-scenario: %s\n", error.what());
    return 2;
  }
  const Setup& setup = *loaded;
  auto session = setup.make_session();
  LiveOptions live;
  live.tuning.lock_memory = options.mlock;
  if (options.priority > 0) live.tuning.fifo_priority = options.priority;
  live.tuning.timer_slack_ns = 1;
  auto logger = spdlog::default_logger();
  logger->set_level(spdlog::level::warn);
  LiveRunner runner(*session, live, logger);
  SilentBus bus;
  const auto started = std::chrono::steady_clock::now();
  const LiveResult result = runner.run(bus);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::printf("%s", run_summary(*session, result).render_text().c_str());
  std::printf(
      "RESULT scenario=%s wall_s=%.1f simulated_s=%.3f overruns=%llu skipped=%llu wake_p99_us=%.1f "
      "wake_max_us=%.1f compute_p99_us=%.1f compute_max_us=%.1f\n",
      options.scenario.c_str(), wall, static_cast<double>(session->model_steps()) * 1e-3,
      static_cast<unsigned long long>(result.timing.overruns),
      static_cast<unsigned long long>(result.timing.skipped_ticks),
      static_cast<double>(result.timing.wake_latency.p99) / 1000.0,
      static_cast<double>(result.timing.wake_latency.max) / 1000.0,
      static_cast<double>(result.timing.compute_time.p99) / 1000.0,
      static_cast<double>(result.timing.compute_time.max) / 1000.0);
  return 0;
}

}  // namespace

// `session_bench ticks [NAME] [--ticks N]`: N ticks of the session driving scenario NAME (none:
// driven over CAN, as BM_SessionTick), restarted when the manoeuvre ends, for instruction counts that
// do not depend on the machine's load:
//   valgrind --tool=callgrind --toggle-collect='hilemu::hil::Session::tick*' session_bench ticks NAME
// gives the instructions of Session::tick alone; divide by N.
int run_ticks(const std::string& name, std::uint64_t ticks) {
  std::optional<ScenarioBench> made;
  try {
    made.emplace(name);
  } catch (const SetupError& error) {
    std::fprintf(stderr, "%s\n", error.what());
    return 2;
  }
  ScenarioBench& bench = *made;
  // Ticks that began between two runs (or after the last): the pause, its last commands held while
  // the run is analysed on another thread. The instructions counted in Session::tick over all ticks,
  // divided by the others, bound the cost of a driving tick from above.
  std::uint64_t pause_ticks = 0;
  for (std::uint64_t tick = 0; tick < ticks; ++tick) {
    if (bench.session->between_runs()) ++pause_ticks;
    if (!bench.tick()) bench.restart();
  }
  std::printf("RESULT scenario=%s ticks=%llu pause_ticks=%llu\n", name.empty() ? "(driver over CAN)" : name.c_str(),
              static_cast<unsigned long long>(ticks), static_cast<unsigned long long>(pause_ticks));
  return 0;
}

// The CPU time of each tick on the calling thread (CLOCK_THREAD_CPUTIME_ID: what the tick cost, not
// what preemption by other processes added), over a whole scenario, with the run's analysis inside
// the tick that ends it (--between-runs 0) or on its own thread during the pause: the worst ticks
// are where a run ends. No loop, no sleeping: the ticks back to back.
int run_tick_cpu(const std::string& name, double between_runs) {
  SetupOptions options;
  options.scenario = name;
  options.between_runs = between_runs;
  if (name == "fmvss126") options.scenario_options["esc"] = 1.0;
  std::optional<Setup> setup;
  try {
    setup.emplace(load_setup(options));
  } catch (const SetupError& error) {
    std::fprintf(stderr, "%s\n", error.what());
    return 2;
  }
  auto session = setup->make_session();
  const auto cpu_ns = [] {
    timespec now{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
    return static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
  };
  std::vector<std::int64_t> costs;
  std::uint64_t worst_tick = 0;
  for (std::uint64_t tick = 0; !session->manoeuvre_finished(); ++tick) {
    const std::int64_t begin = cpu_ns();
    benchmark::DoNotOptimize(session->tick(tick, {}));
    costs.push_back(cpu_ns() - begin);
    if (costs.back() > costs[worst_tick]) worst_tick = tick;
  }
  const std::int64_t worst = costs[worst_tick];
  std::vector<std::int64_t> sorted = costs;
  std::sort(sorted.begin(), sorted.end());
  const auto quantile = [&](double q) {
    return static_cast<double>(sorted[static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1))]) / 1000.0;
  };
  // The ten dearest ticks: with the analysis in the tick, the ends of the runs.
  std::vector<std::int64_t> top(sorted.end() - std::min<std::ptrdiff_t>(10, std::ssize(sorted)), sorted.end());
  std::printf(
      "RESULT scenario=%s between_runs_s=%g ticks=%zu cpu_us_p50=%.1f p99=%.1f p99.99=%.1f max=%.1f (tick %llu)",
      name.c_str(), between_runs, costs.size(), quantile(0.5), quantile(0.99), quantile(0.9999),
      static_cast<double>(worst) / 1000.0, static_cast<unsigned long long>(worst_tick));
  std::printf(" ten_dearest_us=");
  for (const std::int64_t cost : top) std::printf("%.0f,", static_cast<double>(cost) / 1000.0);
  // The ticks that begin a run (the first is the session's set-up, not a tick): vehicle reset, the
  // driver built, the recording buffers sized.
  std::vector<std::int64_t> starts;
  for (const std::uint64_t start : session->scenario_run_ticks()) {
    if (start > 0 && start <= costs.size()) starts.push_back(costs[start - 1]);
  }
  std::sort(starts.begin(), starts.end());
  if (!starts.empty()) {
    std::printf(" run_start_ticks=%zu median_us=%.1f max_us=%.1f", starts.size(),
                static_cast<double>(starts[starts.size() / 2]) / 1000.0, static_cast<double>(starts.back()) / 1000.0);
  }
  std::printf("\n");
  return 0;
}

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "realtime-scenario") == 0) {
    RealtimeScenarioOptions options;
    CLI::App app{"session_bench realtime-scenario: a whole scenario live in real time (no CAN)"};
    app.add_option("--scenario", options.scenario, "a scenario of hilemu scenario --list")->capture_default_str();
    app.add_option("--option", options.options,
                   "NAME=VALUE, as hilemu run --scenario-option (default for fmvss126: esc=1)");
    app.add_option("--between-runs", options.between_runs, "s, as hilemu run --between-runs")->capture_default_str();
    app.add_option("--priority", options.priority, "SCHED_FIFO priority (0: SCHED_OTHER)");
    app.add_flag("--mlock", options.mlock, "mlockall before the loop");
    try {
      app.parse(argc - 1, argv + 1);
    } catch (const CLI::ParseError& error) {
      return app.exit(error);
    }
    return run_realtime_scenario(options);
  }
  if (argc >= 2 && std::strcmp(argv[1], "ticks") == 0) {
    std::string name;
    std::uint64_t ticks = 100000;
    CLI::App app{"session_bench ticks: run the session for instruction counts (valgrind --tool=callgrind)"};
    app.add_option("name", name, "scenario of hilemu scenario --list (none: driver over CAN)");
    app.add_option("--ticks", ticks, "ticks of 1 ms to run")->capture_default_str();
    try {
      app.parse(argc - 1, argv + 1);
    } catch (const CLI::ParseError& error) {
      return app.exit(error);
    }
    return run_ticks(name, ticks);
  }
  if (argc >= 2 && std::strcmp(argv[1], "tick-cpu") == 0) {
    std::string name = "fmvss126";
    double between_runs = default_between_runs;
    CLI::App app{"session_bench tick-cpu: the CPU time of every tick of a scenario, worst ticks"};
    app.add_option("name", name, "scenario of hilemu scenario --list")->capture_default_str();
    app.add_option("--between-runs", between_runs, "s, as hilemu run --between-runs (0: analysis in the tick)")
        ->capture_default_str();
    try {
      app.parse(argc - 1, argv + 1);
    } catch (const CLI::ParseError& error) {
      return app.exit(error);
    }
    return run_tick_cpu(name, between_runs);
  }
  if (argc >= 2 && std::strcmp(argv[1], "latency") == 0) {
    LatencyOptions options;
    CLI::App app{"session_bench latency: end-to-end latency through the live loop (no CAN)"};
    app.add_option("--ticks", options.ticks, "ticks of 1 ms to run")->capture_default_str();
    app.add_option("--cycle", options.cycle, "tick: STEERING_ANGLE_SENSOR every tick; dbc: every 10 ms")
        ->check(CLI::IsMember({"tick", "dbc"}))
        ->capture_default_str();
    app.add_option("--priority", options.priority, "SCHED_FIFO priority (0: SCHED_OTHER)");
    app.add_flag("--mlock", options.mlock, "mlockall before the loop");
    try {
      app.parse(argc - 1, argv + 1);
    } catch (const CLI::ParseError& error) {
      return app.exit(error);
    }
    return run_latency(options);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
