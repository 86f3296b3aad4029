#include "hil/live/live_runner.hpp"

#include <thread>

#include <boost/asio/executor_work_guard.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "hil/live/timing_window.hpp"

namespace hilemu::hil {
namespace {

class SocketCanPort final : public BusPort {
 public:
  SocketCanPort(can_io::SocketCanBus& bus, std::size_t capacity) : bus_(bus), scratch_(capacity) {}

  std::size_t receive(std::span<can::TimedFrame> frames) noexcept override {
    const std::size_t wanted = std::min(frames.size(), scratch_.size());
    const std::size_t count = bus_.receive(std::span(scratch_.data(), wanted));
    for (std::size_t index = 0; index < count; ++index) {
      frames[index].frame = scratch_[index].frame;
      frames[index].monotonic_time = scratch_[index].monotonic_time;
      frames[index].time = scratch_[index].time;
    }
    return count;
  }
  can_io::SendStatus send(const Frame& frame) noexcept override { return bus_.send(frame); }
  bool poll_event(can_io::BusEvent& event) noexcept override { return bus_.try_pop_event(event); }

 private:
  can_io::SocketCanBus& bus_;
  std::vector<can::TimedFrame> scratch_;
};

realtime::LoopConfig loop_config(const Session& session, const LiveOptions& options) {
  realtime::LoopConfig config;
  config.step = session.step();
  config.overrun_policy = options.overrun_policy;
  config.tick_limit = options.tick_limit;
  return config;
}

}  // namespace

LiveRunner::LiveRunner(Session& session, LiveOptions options, std::shared_ptr<spdlog::logger> logger,
                       TickObserver* observer)
    : session_(session),
      options_(std::move(options)),
      logger_(logger ? std::move(logger) : spdlog::default_logger()),
      observer_(observer),
      loop_(clock_, loop_config(session, options_)) {}

LiveResult LiveRunner::run() {
  boost::asio::io_context io;
  can_io::BusOptions bus_options = options_.bus;
  if (!bus_options.logger) bus_options.logger = logger_;
  bus_options.receive_queue_capacity = std::max(bus_options.receive_queue_capacity, options_.receive_capacity);
  auto bus = std::make_unique<can_io::SocketCanBus>(io, std::move(bus_options));
  auto work = boost::asio::make_work_guard(io);
  std::thread io_thread([&io] { io.run(); });
  SocketCanPort port(*bus, options_.receive_capacity);
  LiveResult result;
  try {
    result = run_with(port);
  } catch (...) {
    work.reset();
    io.stop();
    io_thread.join();
    throw;
  }
  result.bus = bus->statistics();
  work.reset();
  io.stop();
  io_thread.join();
  return result;
}

LiveResult LiveRunner::run_with(BusPort& bus) {
  LiveResult result;
  // Threads that must not inherit the loop's priority exist by now; tune this thread only.
  realtime::TuningReport tuning = realtime::apply_tuning(options_.tuning);
  for (const realtime::TuningResult& step : tuning.results) {
    if (step.applied) {
      logger_->info("{}", step.message);
    } else {
      logger_->warn("{}", step.message);
    }
  }
  result.tuning = tuning.results;

  std::vector<can::TimedFrame> received(std::max<std::size_t>(options_.receive_capacity, 1));
  const std::uint64_t window_ticks =
      std::max<std::int64_t>(1, options_.timing_window.count() / session_.step().count());
  auto earlier = std::make_unique<realtime::HistogramSnapshot>();
  auto later = std::make_unique<realtime::HistogramSnapshot>();
  std::uint64_t next_window = window_ticks;
  TimingFigures timing;
  const auto send_all = [&](std::span<const Frame> frames) {
    for (const Frame& frame : frames) {
      const can_io::SendStatus status = bus.send(frame);
      ++result.send_results[static_cast<std::size_t>(status)];
      if (status == can_io::SendStatus::sent || status == can_io::SendStatus::queued) ++result.frames_sent;
    }
  };

  const auto on_tick = [&](const realtime::Tick& tick) {
    const TimingFigures* new_timing = nullptr;
    if (tick.index >= next_window) {
      // Once per window (34 KiB copy + two bucket scans, ~20 us): the status frame's figures.
      *later = loop_.statistics().wake_latency().snapshot();
      const WindowFigures window = window_figures(*earlier, *later);
      std::swap(earlier, later);
      const realtime::TimingSummary summary = loop_.statistics().summary();
      timing.wakeup_latency_p99 = static_cast<double>(window.p99) * 1e-9;
      timing.wakeup_latency_max = static_cast<double>(window.max) * 1e-9;
      timing.overruns = summary.overruns;
      timing.skipped_ticks = summary.skipped_ticks;
      session_.set_timing(timing);
      new_timing = &timing;
      next_window = tick.index + window_ticks;
    }
    std::size_t count = 0;
    while (count < received.size()) {
      const std::size_t got = bus.receive(std::span(received.data() + count, received.size() - count));
      if (got == 0) break;
      count += got;
    }
    result.frames_received += count;
    const std::span<const can::TimedFrame> frames(received.data(), count);
    const std::span<const Frame> sent = session_.tick(tick.index, frames);
    send_all(sent);
    can_io::BusEvent event;
    while (bus.poll_event(event)) {
      const auto kind = static_cast<std::size_t>(event.kind);
      if (kind < result.events.size()) ++result.events[kind];
    }
    if (observer_ != nullptr) observer_->on_tick(tick.index, frames, sent, new_timing);
  };

  result.loop = loop_.run(on_tick);
  const std::span<const Frame> final_frames = session_.finish();
  send_all(final_frames);
  if (observer_ != nullptr) observer_->on_finish(session_.last_tick().value_or(0), final_frames);
  result.timing = loop_.statistics().summary();
  return result;
}

std::string describe(const LiveResult& result) {
  std::string text;
  const auto line = [&text](const std::string& part) { text += part + "\n"; };
  line(fmt::format("bus: {} frames received, {} sent", result.frames_received, result.frames_sent));
  for (std::size_t status = 1; status < result.send_results.size(); ++status) {
    if (result.send_results[status] == 0) continue;
    line(fmt::format("  send {}: {}", can_io::to_string(static_cast<can_io::SendStatus>(status)),
                     result.send_results[status]));
  }
  for (std::size_t kind = 0; kind < result.events.size(); ++kind) {
    if (result.events[kind] == 0) continue;
    line(
        fmt::format("  event {}: {}", can_io::to_string(static_cast<can_io::BusEventKind>(kind)), result.events[kind]));
  }
  if (result.bus) {
    const can_io::BusStatistics& bus = *result.bus;
    line(
        fmt::format("  link {}, down {} times, removed {} times, reattached {} times; kernel receive drops {}, "
                    "receive queue overflows {}, retried sends {}",
                    can_io::to_string(bus.link_state), bus.link_down_events, bus.link_removed_events, bus.reattachments,
                    bus.kernel_receive_drops, bus.receive_queue_overflows, bus.frames_sent_after_retry));
  }
  return text;
}

}  // namespace hilemu::hil
