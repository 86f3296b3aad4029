#pragma once
// The one exception type of the can_io layer. It is thrown only while setting a bus up (bad options,
// no such interface, SocketCAN missing from the kernel), never on the per-frame paths, which report
// through return values, counters and events instead. Exit status 2: the bus asked for cannot be used.

#include "common/error.hpp"

namespace hilemu::can_io {

class TransportError : public Error {
 public:
  using Error::Error;
};

}  // namespace hilemu::can_io
