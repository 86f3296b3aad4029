#include "tests/hilemu/core_support.hpp"

#include <algorithm>
#include <stdexcept>

#include "dbc/parser.hpp"
#include "emulator/parameter_loader.hpp"

namespace hilemu::hil::testing {

std::string source_path(const std::string& relative) { return std::string(HILEMU_SOURCE_DIR) + "/" + relative; }

const dbc::Database& vehicle_database() {
  static const dbc::Database database = [] {
    auto result = dbc::load_file(source_path("dbc/hilemu_vehicle.dbc"));
    if (!result.ok()) throw std::runtime_error("cannot load dbc/hilemu_vehicle.dbc");
    return std::move(*result.database);
  }();
  return database;
}

const SignalMapping& vehicle_mapping() {
  static const SignalMapping mapping = [] {
    auto result = load_mapping(source_path("dbc/hilemu_vehicle.mapping.toml"), vehicle_database());
    if (!result.ok()) throw std::runtime_error("cannot load the shipped mapping: " + result.errors.front());
    return std::move(*result.mapping);
  }();
  return mapping;
}

std::unique_ptr<Session> make_session(double initial_speed, double step, NoticeSink* notices,
                                      const SignalMapping* mapping, const std::string& preset) {
  static const auto parameters = emulator::load_preset(preset);
  const auto& chosen = preset == "semar_t" ? parameters : emulator::load_preset(preset);
  SessionOptions options;
  options.initial_speed = initial_speed;
  return std::make_unique<Session>(vehicle_database(), mapping ? *mapping : vehicle_mapping(),
                                   emulator::Vehicle(chosen, step), options, notices);
}

Frame input_frame(const std::string& message_name, const std::map<std::string, double>& values, std::uint64_t counter,
                  const SignalMapping* mapping) {
  const SignalMapping& chosen = mapping ? *mapping : vehicle_mapping();
  const dbc::Message& message = *vehicle_database().find_message(message_name);
  std::vector<std::optional<double>> physical(message.signals().size());
  for (const auto& [name, value] : values) physical[*message.signal_index(name)] = value;
  Frame frame = message.empty_frame();
  if (!message.encode(physical, frame)) throw std::runtime_error("cannot encode " + message_name);
  const InputMapping* input = chosen.find_input(message_name);
  if (input != nullptr && input->e2e.counter) {
    message.signals()[input->e2e.counter->signal_index].insert_raw(counter % input->e2e.counter->modulus, frame);
  }
  if (input != nullptr && input->e2e.crc) {
    message.signals()[input->e2e.crc_signal_index].insert_raw(protected_crc(*input->e2e.crc, frame.payload()), frame);
  }
  return frame;
}

double decoded(const Frame& frame, const std::string& message, const std::string& signal) {
  return vehicle_database().find_message(message)->find_signal(signal)->decode(frame);
}

std::vector<Frame> frames_of(std::span<const can::TimedFrame> sent) {
  std::vector<Frame> frames;
  for (const can::TimedFrame& frame : sent) frames.push_back(frame.frame);
  return frames;
}

std::vector<Frame> frames_with_id(const std::vector<Frame>& frames, std::uint32_t id) {
  std::vector<Frame> selected;
  std::copy_if(frames.begin(), frames.end(), std::back_inserter(selected), [id](const Frame& f) { return f.id == id; });
  return selected;
}

std::size_t NoticeCollector::count(NoticeKind kind) const {
  return static_cast<std::size_t>(
      std::count_if(notices.begin(), notices.end(), [kind](const Notice& notice) { return notice.kind == kind; }));
}

}  // namespace hilemu::hil::testing
