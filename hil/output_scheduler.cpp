#include "hil/output_scheduler.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace hilemu::hil {
namespace {

std::uint64_t to_ticks(std::chrono::nanoseconds duration, std::chrono::nanoseconds step) {
  return static_cast<std::uint64_t>((duration.count() + step.count() / 2) / step.count());
}

}  // namespace

OutputScheduler::OutputScheduler(const SignalMapping& mapping, std::chrono::nanoseconds step,
                                 std::vector<std::string>& warnings)
    : mapping_(mapping), states_(mapping.outputs.size()) {
  for (std::size_t index = 0; index < mapping.outputs.size(); ++index) {
    const OutputMapping& output = mapping.outputs[index];
    State& state = states_[index];
    state.period = std::max<std::uint64_t>(1, to_ticks(output.cycle, step));
    state.phase = to_ticks(output.phase, step) % state.period;
    const auto milliseconds = [](std::chrono::nanoseconds time) { return static_cast<double>(time.count()) / 1e6; };
    if (output.cycle.count() % step.count() != 0) {
      warnings.push_back(
          fmt::format("{}: cycle {:g} ms is not a multiple of the step {:g} ms; sent every {} ticks ({:g} ms)",
                      output.name, milliseconds(output.cycle), milliseconds(step), state.period,
                      milliseconds(step * static_cast<std::int64_t>(state.period))));
    }
    if (output.phase.count() % step.count() != 0) {
      warnings.push_back(fmt::format("{}: phase {:g} ms is not a multiple of the step {:g} ms; rounded to {} ticks",
                                     output.name, milliseconds(output.phase), milliseconds(step), state.phase));
    }
    for (std::size_t page = 0; page < output.pages.size(); ++page) {
      for (const OutputSignalMapping& signal : output.pages[page].signals) {
        if (signal.source.kind != SourceKind::status) state.reads_model = true;
        if (signal.source.kind == SourceKind::status &&
            signal.source.index == static_cast<std::uint32_t>(StatusQuantity::emulator_state) && !state.status_page) {
          state.status_page = page;
        }
      }
    }
  }
}

Frame& OutputScheduler::next_frame(std::size_t output, std::vector<can::TimedFrame>& frames) const noexcept {
  can::TimedFrame& sent = frames.emplace_back();
  sent.channel = mapping_.outputs[output].bus;
  sent.timestamp_source = can::TimestampSource::simulated;
  sent.direction = can::Direction::transmit;
  return sent.frame;
}

bool OutputScheduler::State::due_in(std::uint64_t first, std::uint64_t last) const noexcept {
  // The first due tick at or after `first`.
  const std::uint64_t next = first <= phase ? phase : phase + (first - phase + period - 1) / period * period;
  return next <= last;
}

bool OutputScheduler::any_due(std::uint64_t first, std::uint64_t last) const noexcept {
  return std::any_of(states_.begin(), states_.end(),
                     [first, last](const State& state) { return state.due_in(first, last); });
}

void OutputScheduler::emit_due(std::uint64_t first, std::uint64_t tick, const SourceContext& context,
                               std::vector<can::TimedFrame>& frames, NoticeSink* notices) noexcept {
  const bool stopped = context.status.model_faults > 0 && mapping_.on_fault == ModelFaultPolicy::stop;
  for (std::size_t index = 0; index < states_.size(); ++index) {
    State& state = states_[index];
    if (!state.due_in(first, tick) || (stopped && state.reads_model)) continue;
    if (frames.size() == frames.capacity()) return;  // cannot happen: sized for every output
    const std::size_t page = state.next_page;
    state.next_page = (page + 1) % mapping_.outputs[index].pages.size();
    encode(index, page, tick, context, next_frame(index, frames), notices);
  }
}

void OutputScheduler::emit_final_status(std::uint64_t tick, const SourceContext& context,
                                        std::vector<can::TimedFrame>& frames, NoticeSink* notices) noexcept {
  const bool stopped = context.status.model_faults > 0 && mapping_.on_fault == ModelFaultPolicy::stop;
  for (std::size_t index = 0; index < states_.size(); ++index) {
    if (!states_[index].status_page || frames.size() == frames.capacity()) continue;
    if (stopped && states_[index].reads_model) continue;
    encode(index, *states_[index].status_page, tick, context, next_frame(index, frames), notices);
  }
}

void OutputScheduler::encode(std::size_t output_index, std::size_t page_index, std::uint64_t tick,
                             const SourceContext& context, Frame& frame, NoticeSink* notices) noexcept {
  const OutputMapping& output = mapping_.outputs[output_index];
  const OutputPage& page = output.pages[page_index];
  State& state = states_[output_index];
  frame = page.template_frame;
  const auto notify = [&](NoticeKind kind, const OutputSignalMapping& mapped, double value) {
    if (notices == nullptr) return;
    notices->publish({.kind = kind,
                      .tick = tick,
                      .output = static_cast<std::int32_t>(output_index),
                      .signal_index = mapped.signal_index,
                      .value = value});
  };
  const bool invalid = context.status.model_faults > 0 && mapping_.on_fault == ModelFaultPolicy::invalid;
  const bool filtered = filter_ != nullptr && filtered_[output_index] != 0;
  for (const OutputSignalMapping& mapped : page.signals) {
    const dbc::Signal& signal = *mapped.signal;
    if (invalid && mapped.source.kind != SourceKind::status) {
      signal.insert_raw(mapped.invalid_raw, frame);
      continue;
    }
    const double source_value = read_source(mapped.source, context);
    if (!mapped.choice_raw.empty()) {
      const auto choice = static_cast<std::size_t>(source_value);
      signal.insert_raw(choice < mapped.choice_raw.size() ? mapped.choice_raw[choice] : signal.start_raw(), frame);
      continue;
    }
    double value = mapped.conversion.apply(mapped.magnitude ? std::fabs(source_value) : source_value);
    if (filtered) value = filter_->filter(output_index, mapped.signal_index, tick, value);
    if (!std::isfinite(value)) {
      ++state.statistics.not_finite_values;
      notify(NoticeKind::output_not_finite, mapped, value);
      signal.insert_raw(signal.start_raw(), frame);
      continue;
    }
    if (mapped.wrap > 0.0) {
      value -= std::floor(value / mapped.wrap) * mapped.wrap;
      // Rounded to the signal's resolution, 359.996 deg (0.01 deg steps) would be 360: that is 0.
      std::uint64_t rounded = 0;
      if (signal.physical_to_raw(value, rounded, false) == dbc::EncodeStatus::ok &&
          signal.raw_to_physical(rounded) >= mapped.wrap) {
        value = 0.0;
      }
    }
    // Saturated: the value does not round into the range (300.004 with 0.01 steps is 300.00).
    const double half_step = signal.value_type() == dbc::ValueType::integer ? std::fabs(signal.factor()) / 2.0 : 0.0;
    if (value < mapped.lower - half_step || value > mapped.upper + half_step) {
      if (mapped.count_saturation) {
        ++state.statistics.saturated_values;
        ++saturated_;
        notify(NoticeKind::output_saturated, mapped, value);
      }
    }
    value = std::clamp(value, mapped.lower, mapped.upper);
    std::uint64_t raw = 0;
    if (signal.physical_to_raw(value, raw, false) != dbc::EncodeStatus::ok) raw = signal.start_raw();
    signal.insert_raw(raw, frame);
  }
  if (output.e2e.counter) {
    output.message->signals()[output.e2e.counter->signal_index].insert_raw(state.counter, frame);
    state.counter = (state.counter + 1) % output.e2e.counter->modulus;
  }
  if (output.e2e.crc) {
    const std::uint8_t crc = protected_crc(*output.e2e.crc, frame.payload());
    output.message->signals()[output.e2e.crc_signal_index].insert_raw(crc, frame);
  }
  ++state.statistics.frames;
}

}  // namespace hilemu::hil
