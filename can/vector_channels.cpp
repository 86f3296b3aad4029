#include "can/vector_channels.hpp"

#include <charconv>

#include "can/frame_log.hpp"

namespace hilemu::can {

std::optional<unsigned> plain_channel_number(std::string_view name, unsigned max_number) {
  if (name.empty() || name.front() == '0' || name.size() > 10) return std::nullopt;
  unsigned value = 0;
  const auto [end, error] = std::from_chars(name.data(), name.data() + name.size(), value);
  if (error != std::errc() || end != name.data() + name.size() || value > max_number) return std::nullopt;
  return value;
}

bool VectorChannelNumbers::taken(unsigned number) const {
  for (const auto& each : numbers_) {
    if (each.second == number) return true;
  }
  return false;
}

std::optional<VectorChannelNumbers::Assigned> VectorChannelNumbers::assign(std::string_view name, Channel index) {
  for (const auto& [known, number] : numbers_) {
    if (known == name) return Assigned{number, false};
  }
  if (numbers_.size() >= ChannelNames::max_channels) return std::nullopt;
  if (const auto plain = plain_channel_number(name, max_number_); plain && !taken(*plain)) {
    numbers_.emplace_back(std::string(name), *plain);
    return Assigned{*plain, false};
  }
  unsigned number = unsigned{index} + 1;
  while (number > max_number_ || number == 0 || taken(number)) number = number >= max_number_ ? 1 : number + 1;
  numbers_.emplace_back(std::string(name), number);
  return Assigned{number, true};
}

}  // namespace hilemu::can
