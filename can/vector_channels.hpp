#pragma once
// Channel numbers of the Vector formats (ASC, BLF carry a number per frame, 1 = CAN 1) and the
// names hilemu's frames carry (vcan0). A writer gives a name that is a number (1..max) that number,
// and any other name the entry's channel index + 1 (or the next free number) and declares it, in a
// comment the format's other readers pass over, so that hilemu reads the name back.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "can/timed_frame.hpp"

namespace hilemu::can {

class VectorChannelNumbers {
 public:
  struct Assigned {
    unsigned number = 0;
    bool declare = false;  // new, and not a number: the writer declares "channel N is NAME"
  };
  explicit VectorChannelNumbers(unsigned max_number) : max_number_(max_number) {}
  // nullopt when all channels (ChannelNames::max_channels) are used.
  std::optional<Assigned> assign(std::string_view name, Channel index);

 private:
  bool taken(unsigned number) const;
  unsigned max_number_;
  std::vector<std::pair<std::string, unsigned>> numbers_;
};

// The number a channel name is, when it is one written plainly (1..max_number, no leading zero).
std::optional<unsigned> plain_channel_number(std::string_view name, unsigned max_number);

}  // namespace hilemu::can
