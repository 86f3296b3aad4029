#pragma once
// The one exception type of the can_io layer. It is thrown only while setting a bus up (bad options,
// no such interface, SocketCAN missing from the kernel), never on the per-frame paths, which report
// through return values, counters and events instead.

#include <stdexcept>
#include <string>

namespace hilemu::can_io {

class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace hilemu::can_io
