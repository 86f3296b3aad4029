#pragma once
// The hand-over between the control endpoint's thread and the loop thread: two bounded lock-free
// single-producer/single-consumer queues of Command pointers (boost::lockfree::spsc_queue), one to
// the loop, one back with the answers, and an eventfd the loop writes to wake the endpoint when
// answers wait. The endpoint allocates each command and frees it when the answer comes back; the
// loop only moves pointers, fills in fixed-size answers and writes 8 bytes to the eventfd: no
// allocation, no lock, no blocking. At most `capacity` commands are in flight; beyond that the
// endpoint answers "busy" without queueing (the loop keeps its period whatever clients send).
//
// Loop side, per tick (LiveRunner): before_tick() applies the commands that change the run and
// hands each one's record to the observer (the recording); after_tick() answers the reads with the
// tick's state. A `stop` ends the loop after its tick.

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include <boost/lockfree/spsc_queue.hpp>

#include "hil/control/command.hpp"
#include "hil/session.hpp"

namespace hilemu::hil::control {

// Where the loop hands the record of each applied command (the recorder: control.log). Takes the
// text if it keeps it (moves it out, frees it on another thread); must not block nor allocate.
class CommandRecordSink {
 public:
  virtual ~CommandRecordSink() = default;
  virtual void on_command(std::uint64_t /*tick*/, std::unique_ptr<std::string>& /*record*/) noexcept {}
};

class CommandChannel {
 public:
  explicit CommandChannel(std::size_t capacity = 256);
  ~CommandChannel();  // frees commands still queued either way
  CommandChannel(const CommandChannel&) = delete;
  CommandChannel& operator=(const CommandChannel&) = delete;

  // Endpoint thread. False (the command stays the caller's) when `capacity` are in flight.
  bool submit(std::unique_ptr<Command>& command) noexcept;
  // Endpoint thread: the next answered command, or null.
  std::unique_ptr<Command> take_answer() noexcept;
  // Readable when answers wait (read it to clear: clear_wakeup()).
  int wakeup_fd() const noexcept { return wakeup_fd_; }
  void clear_wakeup() noexcept;
  std::size_t in_flight() const noexcept { return in_flight_; }
  std::size_t capacity() const noexcept { return capacity_; }

  // Loop thread: before Session::tick(tick) and after it.
  void before_tick(Session& session, std::uint64_t tick, CommandRecordSink* records) noexcept;
  void after_tick(const Session& session, std::uint64_t tick) noexcept;
  bool stop_requested() const noexcept { return stop_requested_; }

  // Any thread (figures for the summary).
  std::uint64_t commands_applied() const noexcept { return applied_.load(std::memory_order_relaxed); }
  std::uint64_t commands_refused() const noexcept { return refused_.load(std::memory_order_relaxed); }
  std::uint64_t markers() const noexcept { return markers_.load(std::memory_order_relaxed); }

 private:
  void answer(Command* command) noexcept;

  std::size_t capacity_;
  boost::lockfree::spsc_queue<Command*> requests_;
  boost::lockfree::spsc_queue<Command*> answers_;
  int wakeup_fd_ = -1;
  std::size_t in_flight_ = 0;  // endpoint thread only
  // loop thread
  std::vector<Command*> reads_;  // reserved to capacity: answered after the tick
  bool answered_ = false;
  bool stop_requested_ = false;
  std::atomic<std::uint64_t> applied_{0};
  std::atomic<std::uint64_t> refused_{0};
  std::atomic<std::uint64_t> markers_{0};
};

}  // namespace hilemu::hil::control
