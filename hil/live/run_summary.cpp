#include "hil/live/run_summary.hpp"

#include <cmath>
#include <string>

#include "hil/faults/fault_report.hpp"
#include "hil/model_fault_report.hpp"
#include "hil/scenario_report.hpp"

namespace hilemu::hil {
namespace {

std::string health_name(InputHealth health) {
  switch (health) {
    case InputHealth::waiting:
      return "never received";
    case InputHealth::fresh:
      return "fresh";
    case InputHealth::timed_out:
      return "timed out";
  }
  return "?";
}

void add_histogram(SummarySection& parent, std::string key, std::string title,
                   const realtime::HistogramSummary& histogram) {
  const auto us = [](double nanoseconds) { return nanoseconds / 1000.0; };
  parent.section(std::move(key), std::move(title))
      .quantity("min", "min", us(static_cast<double>(histogram.min)), "", 1)
      .quantity("p50", "p50", us(static_cast<double>(histogram.p50)), "", 1)
      .quantity("p90", "p90", us(static_cast<double>(histogram.p90)), "", 1)
      .quantity("p99", "p99", us(static_cast<double>(histogram.p99)), "", 1)
      .quantity("p99.9", "p99.9", us(static_cast<double>(histogram.p999)), "", 1)
      .quantity("max", "max", us(static_cast<double>(histogram.max)), "", 1)
      .quantity("mean", "mean", us(histogram.mean), "", 1)
      .count("count", "samples", histogram.count);
}

// The link state, send results and bus events of one bus.
void add_bus_details(SummarySection& section, const BusResult& bus) {
  if (bus.statistics) {
    const can_io::BusStatistics& statistics = *bus.statistics;
    section.text("link_state", "link", can_io::to_string(statistics.link_state))
        .count("link_down_events", "times down", statistics.link_down_events)
        .count("link_removed_events", "times removed", statistics.link_removed_events)
        .count("reattachments", "reattachments", statistics.reattachments)
        .count("kernel_receive_drops", "kernel receive drops", statistics.kernel_receive_drops)
        .count("receive_queue_overflows", "receive queue overflows", statistics.receive_queue_overflows)
        .count("frames_sent_after_retry", "sent after a retry", statistics.frames_sent_after_retry)
        .count("send_dropped_link_down", "to send dropped while the link was not up", statistics.send_dropped_link_down)
        .count("warnings_suppressed", "bus warnings not logged one by one", statistics.warnings_suppressed);
  }
  SummarySection& send = section.section("send", "send");
  for (std::size_t status = 0; status < bus.send_results.size(); ++status) {
    const char* name = can_io::to_string(static_cast<can_io::SendStatus>(status));
    send.count(name, name, bus.send_results[status]);
  }
  SummarySection& events = section.section("events", "events");
  for (std::size_t kind = 0; kind < bus.events.size(); ++kind) {
    const char* name = can_io::to_string(static_cast<can_io::BusEventKind>(kind));
    events.count(name, name, bus.events[kind]);
  }
}

}  // namespace

Summary run_summary(const Session& session, const LiveResult& result) {
  const SignalMapping& mapping = session.mapping();
  const double step = static_cast<double>(session.step().count()) * 1e-9;
  Summary summary("", "hilemu run");
  summary.count("ticks", "ticks", result.loop.ticks_run)
      .quantity("step_s", "step", step, "s")
      .quantity("simulated_s", "simulated", static_cast<double>(session.model_steps()) * step, "s", 3)
      .count("model_steps", "model steps", session.model_steps())
      .text("stop_reason", "stopped by",
            result.stopped_by_control                                             ? "control (a stop command)"
            : result.loop.reason == realtime::StopReason::tick_limit_reached      ? "duration"
            : result.loop.reason == realtime::StopReason::callback_returned_false ? "end of the manoeuvre"
                                                                                  : "signal")
      .text("emulator_state", "emulator state", std::string(to_string(session.status().state)));

  add_model_section(summary, session);
  add_scenario_section(summary, session);
  faults::add_fault_section(summary, session);

  if (result.lock_step) {
    // Lock-step runs on a virtual clock: the timing section below is all zeros by construction.
    summary.section("lock_step", "lock-step (virtual clock: the timing figures are zero)")
        .count("waits", "ticks that waited for the ECU", result.lock_step->waits)
        .count("timeouts", "waits timed out", result.lock_step->timeouts)
        .count("dropped_frames", "frames dropped (more ahead of their tick than the stage holds)",
               result.lock_step->dropped_frames);
  }

  SummarySection& timing = summary.section("timing", "timing");
  timing.count("ticks", "ticks", result.timing.ticks)
      .count("overruns", "overruns", result.timing.overruns)
      .count("skipped_ticks", "skipped", result.timing.skipped_ticks);
  add_histogram(timing, "wake_latency_us", "wake-up latency us", result.timing.wake_latency);
  add_histogram(timing, "start_latency_us", "start latency us", result.timing.start_latency);
  add_histogram(timing, "compute_time_us", "compute time us", result.timing.compute_time);

  const ReceiveStatistics& received = session.inputs().statistics();
  summary.section("received", "received")
      .count("frames", "frames", received.frames)
      .count("applied", "applied", received.applied)
      .count("bad_crc", "bad CRC", received.bad_crc)
      .count("bad_counter", "bad alive counter", received.bad_counter)
      .count("resynchronising", "alive counter resynchronising", received.resynchronising)
      .count("wrong_length", "wrong length", received.wrong_length)
      .count("unknown_id", "unknown id", received.unknown_id)
      .count("wrong_bus", "inputs on another bus", received.wrong_bus)
      .count("not_an_input", "of other messages ignored", received.not_an_input);
  SummarySection& inputs = summary.section("inputs", "inputs");
  for (std::size_t index = 0; index < mapping.inputs.size(); ++index) {
    const InputStatistics& input = session.inputs().statistics(index);
    inputs.section(mapping.inputs[index].name, mapping.inputs[index].name)
        .text("health", "", health_name(session.inputs().health(index)))
        .count("applied", "applied", input.applied)
        .count("timeouts", "timeouts", input.timeouts)
        .count("bad_crc", "bad CRC", input.bad_crc)
        .count("repeated_counter", "repeated counter", input.repeated_counter)
        .count("skipped_counter", "skipped counter", input.skipped_counter)
        .count("resynchronising", "counter resynchronising", input.resynchronising)
        .count("wrong_length", "wrong length", input.wrong_length)
        .count("out_of_range_values", "values limited", input.out_of_range_values)
        .count("invalid_values", "invalid values", input.invalid_values);
  }
  SummarySection& outputs = summary.section("outputs", "outputs");
  for (std::size_t index = 0; index < mapping.outputs.size(); ++index) {
    const OutputStatistics& output = session.outputs().statistics(index);
    outputs.section(mapping.outputs[index].name, mapping.outputs[index].name)
        .count("frames", "frames", output.frames)
        .count("saturated_values", "values saturated", output.saturated_values)
        .count("not_finite_values", "values not finite", output.not_finite_values);
  }

  // "bus": every bus together (with one bus, its link, send results and events too, as before
  // several buses); "buses": one section per bus of the mapping.
  SummarySection& bus = summary.section("bus", "bus");
  bus.count("frames_received", "frames received", result.frames_received)
      .count("frames_sent", "frames sent", result.frames_sent);
  if (result.buses.size() == 1) add_bus_details(bus, result.buses.front());
  SummarySection& buses = summary.section("buses", "buses");
  for (std::size_t channel = 0; channel < result.buses.size() && channel < mapping.buses.size(); ++channel) {
    const ReceiveStatistics& on_bus = session.inputs().bus_statistics(static_cast<can::Channel>(channel));
    const BusResult& bus_result = result.buses[channel];
    SummarySection& one = buses.section(mapping.buses[channel].name, mapping.buses[channel].name);
    one.count("frames_received", "frames received", bus_result.frames_received)
        .count("applied", "applied", on_bus.applied)
        .count("rejected", "rejected", on_bus.rejected())
        .count("wrong_bus", "inputs of another bus", on_bus.wrong_bus)
        .count("frames_sent", "frames sent", bus_result.frames_sent);
    if (result.buses.size() > 1) add_bus_details(one, bus_result);
  }

  const emulator::VehicleOutputs& vehicle = session.vehicle_outputs();
  summary.section("vehicle", "vehicle at the end")
      .quantity("speed_m_per_s", "speed", vehicle.vehicle_speed, "m/s", 2)
      .quantity("yaw_rate_rad_per_s", "yaw rate", vehicle.yaw_rate, "rad/s", 4)
      .quantity("lateral_acceleration_m_per_s2", "lateral acceleration", vehicle.lateral_acceleration, "m/s^2", 2)
      .quantity("steering_wheel_angle_rad", "steering wheel", vehicle.steering_wheel_angle, "rad", 4)
      .quantity("position_x_m", "x", vehicle.position_x, "m", 1)
      .quantity("position_y_m", "y", vehicle.position_y, "m", 1);
  return summary;
}

}  // namespace hilemu::hil
