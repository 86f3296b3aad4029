#pragma once
// A bus that stays silent for in-process live runs (tests and benchmarks): it receives nothing,
// accepts every frame it is given and never reports a bus event, so a LiveRunner runs on the
// session's own driver alone (a scenario, lock-step timing out) without a kernel CAN interface.

#include <cstddef>
#include <span>

#include "hil/live/live_runner.hpp"

namespace hilemu::hil::testing {

class SilentBus final : public BusPort {
 public:
  std::size_t receive(std::span<can::TimedFrame>) noexcept override { return 0; }
  can_io::SendStatus send(const Frame&) noexcept override { return can_io::SendStatus::sent; }
  bool poll_event(can_io::BusEvent&) noexcept override { return false; }
};

}  // namespace hilemu::hil::testing
