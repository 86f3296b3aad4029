#include "hil/faults/fault_stage.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "hil/e2e_protection.hpp"
#include "hil/faults/fault_random.hpp"

namespace hilemu::hil::faults {
namespace {

bool is_signal_fault(FaultKind kind) { return target_of(kind) == FaultTarget::signal; }

}  // namespace

FaultStage::FaultStage(const SignalMapping& mapping, std::chrono::nanoseconds step, const FaultSchedule* schedule)
    : mapping_(mapping), step_(step), filtered_(std::max<std::size_t>(mapping.outputs.size(), 1), 0) {
  faults_.reserve(max_faults);
  on_output_.resize(filtered_.size());
  for (std::vector<std::uint8_t>& list : on_output_) list.reserve(max_faults);
  delays_.reserve(max_faults);
  bus_faults_.reserve(max_faults);
  if (schedule == nullptr) return;
  seed_ = schedule->seed;
  if (schedule->faults.size() > max_faults) {
    throw FaultError(
        {fmt::format("faults: error: {} faults; a run holds at most {}", schedule->faults.size(), max_faults)});
  }
  for (const FaultSpec& spec : schedule->faults) {
    std::string name;
    if (std::string error = add(spec, 0, name); !error.empty()) throw FaultError({error});
  }
}

std::string FaultStage::add(FaultSpec spec, std::uint64_t now, std::string& name) {
  if (spec.name.empty()) {
    std::uint64_t number = entered_ + 1;
    const auto taken = [this](const std::string& candidate) {
      return std::any_of(faults_.begin(), faults_.end(),
                         [&](const Fault& fault) { return fault.spec.name == candidate && !fault.cleared; });
    };
    while (taken(fmt::format("fault-{}", number))) ++number;
    spec.name = fmt::format("fault-{}", number);
  }
  const std::string& where = spec.where.empty() ? spec.name : spec.where;
  for (const Fault& fault : faults_) {
    if (fault.spec.name == spec.name && !fault.cleared && fault.end > now) {
      return fmt::format("{}: error: fault '{}': a fault of that name is active or scheduled (clear it first)", where,
                         spec.name);
    }
  }
  Fault fault;
  fault.start = std::max(spec.start_tick.value_or(now), now);
  if (spec.end_tick) {
    fault.end = *spec.end_tick;
  } else if (spec.duration_ticks) {
    fault.end = fault.start + *spec.duration_ticks;
  }
  if (fault.end <= fault.start) {
    return fmt::format("{}: error: fault '{}': it ends (tick {}) before it would start (tick {})", where, spec.name,
                       fault.end, fault.start);
  }
  if (spec.output >= mapping_.outputs.size() && target_of(spec.kind) != FaultTarget::bus &&
      target_of(spec.kind) != FaultTarget::input) {
    return fmt::format("{}: error: fault '{}': its output is not in this mapping", where, spec.name);
  }
  if (faults_.size() == max_faults) retire_finished(now);
  if (faults_.size() == max_faults) {
    return fmt::format("{}: error: fault '{}': {} faults are active or scheduled, the most a run holds", where,
                       spec.name, max_faults);
  }
  if (spec.kind == FaultKind::signal_delay) {
    for (const OutputPage& page : mapping_.outputs[spec.output].pages) {
      for (const OutputSignalMapping& mapped : page.signals) {
        if (mapped.signal_index == spec.signal_index) fault.mapped = &mapped;
      }
    }
    fault.history.assign(spec.ticks + 1, 0.0);
    fault.sampled_to = fault.start;
  }
  if (spec.kind == FaultKind::message_delay) {
    // The frames of the message within `ticks` ticks: one per cycle, and one more in flight.
    const std::uint64_t period =
        std::max<std::uint64_t>(1, static_cast<std::uint64_t>(mapping_.outputs[spec.output].cycle.count() /
                                                              std::max<std::int64_t>(step_.count(), 1)));
    fault.queue.resize(static_cast<std::size_t>(spec.ticks / period + 2));
  }
  fault.target = target_of(spec.kind);
  fault.number = entered_++;
  fault.spec = std::move(spec);
  name = fault.spec.name;
  faults_.push_back(std::move(fault));
  update_filters();
  return "";
}

std::string FaultStage::clear(std::string_view name, std::uint64_t now) {
  for (Fault& fault : faults_) {
    if (fault.spec.name != name || fault.cleared || fault.end <= now) continue;
    fault.cleared = true;
    fault.end = std::max(fault.start, now);  // not started yet: it never acts
    update_filters();
    return "";
  }
  std::vector<std::string> names;
  for (const Fault& fault : faults_) {
    if (!fault.cleared && fault.end > now) names.push_back("'" + fault.spec.name + "'");
  }
  std::string list;
  for (const std::string& entry : names) list += (list.empty() ? "" : ", ") + entry;
  return fmt::format("fault.clear: error: no active or scheduled fault named '{}' ({})", name,
                     names.empty() ? std::string("there is none") : "faults: " + list);
}

std::size_t FaultStage::clear_all(std::uint64_t now) {
  std::size_t cleared = 0;
  for (Fault& fault : faults_) {
    if (fault.cleared || fault.end <= now) continue;
    fault.cleared = true;
    fault.end = std::max(fault.start, now);
    ++cleared;
  }
  update_filters();
  return cleared;
}

void FaultStage::retire_finished(std::uint64_t now) {
  // Faults over (and with no delayed frame left) leave the active list for the report.
  const auto finished = [now](const Fault& fault) { return fault.end <= now && fault.queue_size == 0; };
  for (const Fault& fault : faults_) {
    if (!finished(fault)) continue;
    if (retired_.size() == max_listed_finished_faults) {
      ++unlisted_.count;
      unlisted_.frames_affected += retired_.front().frames_affected;
      retired_.pop_front();
    }
    retired_.push_back(status_of(fault));
  }
  faults_.erase(std::remove_if(faults_.begin(), faults_.end(), finished), faults_.end());
}

void FaultStage::update_filters() {
  next_change_ = 0;  // begin_tick() looks at every fault again
  std::fill(filtered_.begin(), filtered_.end(), 0);
  for (std::vector<std::uint8_t>& list : on_output_) list.clear();
  delays_.clear();
  bus_faults_.clear();
  for (std::size_t index = 0; index < faults_.size(); ++index) {
    const Fault& fault = faults_[index];
    const auto number = static_cast<std::uint8_t>(index);
    if (fault.target == FaultTarget::signal || fault.target == FaultTarget::message) {
      on_output_[fault.spec.output].push_back(number);
    }
    if (is_signal_fault(fault.spec.kind) && fault.end > fault.start) filtered_[fault.spec.output] = 1;
    if (fault.spec.kind == FaultKind::message_delay) delays_.push_back(number);
    if (fault.target == FaultTarget::bus) bus_faults_.push_back(number);
  }
}

std::size_t FaultStage::extra_frame_capacity() const noexcept {
  std::size_t extra = 0;
  for (const Fault& fault : faults_) {
    if (fault.spec.kind == FaultKind::message_delay) extra += fault.queue.size();
    if (fault.spec.kind == FaultKind::error_frames || fault.spec.kind == FaultKind::flood) {
      extra += static_cast<std::size_t>(step_.count() / fault.spec.interval_ns) + 2;
    }
  }
  return extra;
}

void FaultStage::begin_tick(std::uint64_t tick) noexcept {
  // Which faults act changes only where one starts or ends: between, the flags stand.
  if (tick < next_change_) return;
  ignoring_ = false;
  messages_ = false;
  buses_ = false;
  next_change_ = open_end;
  for (Fault& fault : faults_) {
    fault.active = fault.start <= tick && tick < fault.end;
    if (fault.start > tick) next_change_ = std::min(next_change_, fault.start);
    if (fault.end > tick) next_change_ = std::min(next_change_, fault.end);
    switch (fault.target) {
      case FaultTarget::input:
        ignoring_ = ignoring_ || fault.active;
        break;
      case FaultTarget::bus:
        buses_ = buses_ || fault.active;
        break;
      case FaultTarget::message:
        messages_ = messages_ || fault.active || (fault.spec.kind == FaultKind::repeat && tick < fault.start);
        break;
      case FaultTarget::signal:
        break;
    }
  }
}

bool FaultStage::ignored(const can::TimedFrame& received) noexcept {
  if (received.error_frame) return false;
  for (Fault& fault : faults_) {
    if (!fault.active || fault.spec.kind != FaultKind::ignore_input) continue;
    const InputMapping& input = mapping_.inputs[fault.spec.input];
    if (received.channel == input.bus && received.frame.id == input.message->id() &&
        received.frame.extended == input.message->is_extended()) {
      ++fault.affected;
      return true;
    }
  }
  return false;
}

void FaultStage::sample(std::uint64_t tick, const SourceContext& context) noexcept {
  for (Fault& fault : faults_) {
    if (fault.spec.kind != FaultKind::signal_delay || !fault.active || fault.mapped == nullptr) continue;
    const OutputSignalMapping& mapped = *fault.mapped;
    const double source = read_source(mapped.source, context);
    const double value = mapped.conversion.apply(mapped.magnitude ? std::fabs(source) : source);
    // Ticks skipped since the last sample take this value too (at most one ring's worth).
    const std::uint64_t size = fault.history.size();
    std::uint64_t from = std::max(fault.sampled_to, tick >= size ? tick - size + 1 : 0);
    for (; from <= tick; ++from) fault.history[from % size] = value;
    fault.sampled_to = tick + 1;
  }
}

double FaultStage::filter(std::size_t output, std::uint32_t signal_index, std::uint64_t tick, double value) noexcept {
  const double step_s = static_cast<double>(step_.count()) / 1e9;
  for (const std::uint8_t index : on_output_[output]) {
    Fault& fault = faults_[index];
    if (!fault.active || fault.spec.signal_index != signal_index || fault.target != FaultTarget::signal) continue;
    ++fault.affected;
    const FaultSpec& spec = fault.spec;
    switch (spec.kind) {
      case FaultKind::stuck:
        value = spec.value;
        break;
      case FaultKind::stuck_last:
        if (!fault.held) {
          fault.held = true;
          fault.held_value = value;
        }
        value = fault.held_value;
        break;
      case FaultKind::offset:
        value += spec.value;
        break;
      case FaultKind::gain:
        value *= spec.value;
        break;
      case FaultKind::drift:
        value += spec.value * static_cast<double>(tick - fault.start) * step_s;
        break;
      case FaultKind::noise:
        value += spec.value * standard_normal(seed_, fault.number, tick);
        break;
      case FaultKind::quantise:
        value = std::round(value / spec.value) * spec.value;
        break;
      case FaultKind::signal_delay: {
        const std::uint64_t from = tick - fault.start >= spec.ticks ? tick - spec.ticks : fault.start;
        value = fault.history[from % fault.history.size()];
        break;
      }
      default:
        break;
    }
  }
  return value;
}

std::size_t FaultStage::output_of(const can::TimedFrame& frame) const noexcept {
  for (std::size_t output = 0; output < mapping_.outputs.size(); ++output) {
    const OutputMapping& mapped = mapping_.outputs[output];
    if (mapped.bus == frame.channel && mapped.message->id() == frame.frame.id &&
        mapped.message->is_extended() == frame.frame.extended) {
      return output;
    }
  }
  return mapping_.outputs.size();
}

void FaultStage::apply_message_faults(std::size_t output, std::uint64_t tick, can::TimedFrame& sent,
                                      bool& keep) noexcept {
  const OutputMapping& mapped = mapping_.outputs[output];
  Frame& frame = sent.frame;
  for (const std::uint8_t index : on_output_[output]) {
    if (!keep) return;
    Fault& fault = faults_[index];
    const FaultSpec& spec = fault.spec;
    if (fault.target != FaultTarget::message) continue;
    if (!fault.active) {
      if (spec.kind == FaultKind::repeat && tick < fault.start) {
        fault.previous = frame;
        fault.has_previous = true;
      }
      continue;
    }
    switch (spec.kind) {
      case FaultKind::drop: {
        ++fault.seen;
        bool drop = true;
        if (spec.drop == DropMode::every) drop = fault.seen % spec.count == 0;
        if (spec.drop == DropMode::burst) drop = fault.seen <= spec.count;
        if (spec.drop == DropMode::probability) {
          drop = unit_interval(fault_random_bits(seed_, fault.number, tick)) < spec.probability;
        }
        if (drop) {
          ++fault.affected;
          keep = false;
        }
        break;
      }
      case FaultKind::stop:
        ++fault.affected;
        keep = false;
        break;
      case FaultKind::message_delay:
        if (fault.queue_size < fault.queue.size()) {
          Delayed& slot = fault.queue[(fault.queue_head + fault.queue_size) % fault.queue.size()];
          slot.frame = sent;
          slot.due = tick + spec.ticks;
          ++fault.queue_size;
          ++delayed_;
        }
        ++fault.affected;
        keep = false;
        break;
      case FaultKind::repeat:
        if (fault.has_previous) {
          frame = fault.previous;
          ++fault.affected;
        } else {
          fault.previous = frame;  // nothing before the window: the first frame is the one repeated
          fault.has_previous = true;
        }
        break;
      case FaultKind::freeze_counter: {
        const dbc::Signal& counter = mapped.message->signals()[mapped.e2e.counter->signal_index];
        if (!fault.held) {
          fault.held = true;
          fault.held_raw = counter.extract_raw(frame);
          break;  // the first frame carries the value the others repeat
        }
        counter.insert_raw(fault.held_raw, frame);
        if (mapped.e2e.crc) {
          mapped.message->signals()[mapped.e2e.crc_signal_index].insert_raw(
              protected_crc(*mapped.e2e.crc, frame.payload()), frame);
        }
        ++fault.affected;
        break;
      }
      case FaultKind::corrupt_crc:
        frame.data[mapped.e2e.crc->crc_byte] ^= 0xFF;
        ++fault.affected;
        break;
      case FaultKind::wrong_length:
        for (std::size_t byte = frame.length; byte < spec.length; ++byte) frame.data[byte] = 0;
        frame.length = spec.length;
        ++fault.affected;
        break;
      default:
        break;
    }
  }
}

void FaultStage::process_outputs(std::uint64_t tick, std::vector<can::TimedFrame>& frames) noexcept {
  if (messages_ || delayed_ > 0) {
    std::size_t kept = 0;
    for (std::size_t index = 0; index < frames.size(); ++index) {
      bool keep = true;
      const std::size_t output = output_of(frames[index]);
      if (output < mapping_.outputs.size()) apply_message_faults(output, tick, frames[index], keep);
      if (keep) {
        if (kept != index) frames[kept] = frames[index];
        ++kept;
      }
    }
    frames.resize(kept);
    // Delayed frames due now, after this tick's own (their bytes as encoded then).
    for (const std::uint8_t index : delays_) {
      Fault& fault = faults_[index];
      while (fault.queue_size > 0 && frames.size() < frames.capacity()) {
        const Delayed& next = fault.queue[fault.queue_head];
        if (next.due > tick) break;
        frames.push_back(next.frame);
        fault.queue_head = (fault.queue_head + 1) % fault.queue.size();
        --fault.queue_size;
        --delayed_;
      }
    }
  }
  if (!buses_) return;
  for (const std::uint8_t index : bus_faults_) {
    Fault& fault = faults_[index];
    if (!fault.active) continue;
    // Frames due before the next tick: the first at the start, then one per interval, each in the
    // tick whose step holds its time (rate x duration frames in a window). Those of ticks that never
    // ran (skipped after an overrun) are not sent late: they are lost with their ticks.
    const std::uint64_t interval = static_cast<std::uint64_t>(fault.spec.interval_ns);
    const std::uint64_t from_ns = (tick - fault.start) * static_cast<std::uint64_t>(step_.count());
    const std::uint64_t until_ns = from_ns + static_cast<std::uint64_t>(step_.count());
    const std::uint64_t due = (until_ns + interval - 1) / interval;
    fault.seen = std::max(fault.seen, (from_ns + interval - 1) / interval);
    while (fault.seen < due && frames.size() < frames.capacity()) {
      can::TimedFrame& added = frames.emplace_back();
      added.channel = fault.spec.bus;
      added.timestamp_source = can::TimestampSource::simulated;
      added.direction = can::Direction::transmit;
      added.frame.id = fault.spec.id;
      added.frame.length = 8;
      if (fault.spec.kind == FaultKind::error_frames) {
        added.error_frame = true;
      } else {
        added.frame.extended = fault.spec.extended;
        for (std::size_t byte = 0; byte < 8; ++byte) {
          added.frame.data[byte] = static_cast<std::uint8_t>(fault.seen >> (8 * byte));  // its number, little-endian
        }
      }
      ++fault.seen;
      ++fault.affected;
    }
  }
}

FaultStatus FaultStage::status_of(const Fault& fault) {
  return {fault.spec.name, fault.spec.kind, fault.spec.target, fault.start, fault.end, fault.affected, fault.cleared};
}

std::vector<FaultStatus> FaultStage::status() const {
  std::vector<FaultStatus> all(retired_.begin(), retired_.end());
  for (const Fault& fault : faults_) all.push_back(status_of(fault));
  return all;
}

}  // namespace hilemu::hil::faults
