#include "hil/live/live_runner.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "hil/live/timing_window.hpp"

namespace hilemu::hil {
namespace {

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
      gate_(options_.lock_step_timeout
                ? std::make_unique<LockStepGate>(session.mapping(), session.step(), *options_.lock_step_timeout,
                                                 std::max<std::size_t>(options_.receive_capacity, 1))
                : nullptr),
      lock_step_clock_(gate_ ? std::make_unique<realtime::LockStepClock>(*gate_) : nullptr),
      loop_(lock_step_clock_ ? static_cast<realtime::Clock&>(*lock_step_clock_) : monotonic_clock_,
            loop_config(session, options_)) {}

LiveResult LiveRunner::run(BusPort& port) {
  BusPort* const ports[] = {&port};
  return run(ports);
}

LiveResult LiveRunner::run(std::span<BusPort* const> ports) {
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
  result.buses.resize(ports.size());

  std::vector<can::TimedFrame> received(std::max<std::size_t>(options_.receive_capacity, 1));
  const std::uint64_t window_ticks =
      std::max<std::int64_t>(1, options_.timing_window.count() / session_.step().count());
  auto earlier = std::make_unique<realtime::HistogramSnapshot>();
  auto later = std::make_unique<realtime::HistogramSnapshot>();
  std::uint64_t next_window = window_ticks;
  TimingFigures timing;
  const auto send_all = [&](std::span<const can::TimedFrame> frames) {
    for (const can::TimedFrame& sent : frames) {
      if (sent.channel >= ports.size()) continue;  // cannot happen: one port per bus of the mapping
      BusResult& bus = result.buses[sent.channel];
      const can_io::SendStatus status =
          sent.error_frame ? ports[sent.channel]->send_error_frame(sent.frame) : ports[sent.channel]->send(sent.frame);
      ++bus.send_results[static_cast<std::size_t>(status)];
      if (status == can_io::SendStatus::sent || status == can_io::SendStatus::queued) {
        ++bus.frames_sent;
        ++result.frames_sent;
      }
    }
  };

  // Frames taken from the buses for the next tick (in lock-step: staged in the gate, which releases
  // each tick's frames, and drains while it waits).
  std::size_t count = 0;
  const auto drain = [&]() noexcept {
    for (std::size_t channel = 0; channel < ports.size(); ++channel) {
      const std::size_t first = count;
      while (count < received.size()) {
        const std::size_t got = ports[channel]->receive(std::span(received.data() + count, received.size() - count));
        if (got == 0) break;
        count += got;
      }
      for (std::size_t index = first; index < count; ++index) {
        received[index].channel = static_cast<can::Channel>(channel);
      }
      result.buses[channel].frames_received += count - first;
      result.frames_received += count - first;
      if (gate_) {
        for (std::size_t index = first; index < count; ++index) gate_->stage(received[index]);
        count = first;
      }
    }
  };
  if (gate_) gate_->bind(drain, loop_.stop_flag());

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
    drain();
    if (gate_) count = gate_->release(tick.index, received);
    const std::span<const can::TimedFrame> frames(received.data(), count);
    if (options_.control != nullptr) options_.control->before_tick(session_, tick.index, observer_);
    const std::span<const can::TimedFrame> sent = session_.tick(tick.index, frames);
    if (options_.control != nullptr) options_.control->after_tick(session_, tick.index);
    count = 0;
    send_all(sent);
    if (gate_) gate_->tick_ran(tick.index);
    for (std::size_t channel = 0; channel < ports.size(); ++channel) {
      can_io::BusEvent event;
      while (ports[channel]->poll_event(event)) {
        const auto kind = static_cast<std::size_t>(event.kind);
        if (kind < can_io::bus_event_kind_count) ++result.buses[channel].events[kind];
      }
    }
    if (observer_ != nullptr) observer_->on_tick(tick.index, frames, sent, new_timing);
    if (options_.control != nullptr && options_.control->stop_requested()) return false;
    return !(options_.stop_when_manoeuvre_ends && session_.manoeuvre_finished());
  };

  result.loop = loop_.run(on_tick);
  const std::span<const can::TimedFrame> final_frames = session_.finish();
  send_all(final_frames);
  if (observer_ != nullptr) observer_->on_finish(session_.last_tick().value_or(0), final_frames);
  result.timing = loop_.statistics().summary();
  result.stopped_by_control = options_.control != nullptr && options_.control->stop_requested();
  if (gate_) result.lock_step = LockStepResult{gate_->waits(), gate_->timeouts(), gate_->dropped()};
  return result;
}

}  // namespace hilemu::hil
