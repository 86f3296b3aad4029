#include "hil/live/socketcan_ports.hpp"

namespace hilemu::hil {

class SocketCanPorts::Port final : public BusPort {
 public:
  explicit Port(can_io::SocketCanBus& bus) : bus_(bus) {}
  std::size_t receive(std::span<can::TimedFrame> frames) noexcept override { return bus_.receive(frames); }
  can_io::SendStatus send(const Frame& frame) noexcept override { return bus_.send(frame); }
  can_io::SendStatus send_error_frame(const Frame& frame) noexcept override { return bus_.send(frame, true); }
  bool poll_event(can_io::BusEvent& event) noexcept override { return bus_.try_pop_event(event); }

 private:
  can_io::SocketCanBus& bus_;
};

SocketCanPorts::SocketCanPorts(std::vector<can_io::BusOptions> buses, std::size_t receive_capacity)
    : work_(boost::asio::make_work_guard(io_)) {
  for (can_io::BusOptions& options : buses) {
    options.receive_queue_capacity = std::max(options.receive_queue_capacity, receive_capacity);
    buses_.push_back(std::make_unique<can_io::SocketCanBus>(io_, std::move(options)));
    owned_ports_.push_back(std::make_unique<Port>(*buses_.back()));
    ports_.push_back(owned_ports_.back().get());
  }
  io_thread_ = std::thread([this] { io_.run(); });
}

SocketCanPorts::~SocketCanPorts() {
  work_.reset();
  io_.stop();
  if (io_thread_.joinable()) io_thread_.join();
}

void SocketCanPorts::add_statistics(LiveResult& result) const {
  for (std::size_t index = 0; index < buses_.size() && index < result.buses.size(); ++index) {
    result.buses[index].statistics = buses_[index]->statistics();
  }
}

}  // namespace hilemu::hil
