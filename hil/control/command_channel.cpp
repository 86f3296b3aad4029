#include "hil/control/command_channel.hpp"

#include <cerrno>
#include <system_error>

#include <sys/eventfd.h>
#include <unistd.h>

namespace hilemu::hil::control {

CommandChannel::CommandChannel(std::size_t capacity)
    : capacity_(std::max<std::size_t>(capacity, 1)), requests_(capacity_), answers_(capacity_) {
  wakeup_fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (wakeup_fd_ < 0) throw std::system_error(errno, std::generic_category(), "eventfd");
  reads_.reserve(capacity_);
}

CommandChannel::~CommandChannel() {
  Command* command = nullptr;
  while (requests_.pop(command)) delete command;
  while (answers_.pop(command)) delete command;
  ::close(wakeup_fd_);
}

bool CommandChannel::submit(std::unique_ptr<Command>& command) noexcept {
  if (in_flight_ >= capacity_) return false;
  if (!requests_.push(command.get())) return false;  // cannot happen: in_flight_ bounds both queues
  command.release();
  ++in_flight_;
  return true;
}

std::unique_ptr<Command> CommandChannel::take_answer() noexcept {
  Command* command = nullptr;
  if (!answers_.pop(command)) return nullptr;
  --in_flight_;
  return std::unique_ptr<Command>(command);
}

void CommandChannel::clear_wakeup() noexcept {
  std::uint64_t value = 0;
  while (::read(wakeup_fd_, &value, sizeof value) == sizeof value) {
  }
}

void CommandChannel::answer(Command* command) noexcept {
  answers_.push(command);  // room for every command in flight
  answered_ = true;
}

void CommandChannel::before_tick(Session& session, std::uint64_t tick, CommandRecordSink* records) noexcept {
  Command* command = nullptr;
  while (requests_.pop(command)) {
    if (!changes_run(command->kind)) {
      reads_.push_back(command);  // within the reserved capacity: no allocation
      continue;
    }
    apply_command(session, *command, tick);
    if (command->ok) {
      applied_.fetch_add(1, std::memory_order_relaxed);
      if (command->kind == CommandKind::marker) markers_.fetch_add(1, std::memory_order_relaxed);
      if (command->kind == CommandKind::stop) stop_requested_ = true;
      if (records != nullptr && command->record) records->on_command(tick, command->record);
    } else {
      refused_.fetch_add(1, std::memory_order_relaxed);
    }
    answer(command);
  }
}

void CommandChannel::after_tick(const Session& session, std::uint64_t tick) noexcept {
  for (Command* read : reads_) {
    answer_read(session, *read, tick);
    read->status.commands_applied = commands_applied();
    read->status.markers = markers();
    answer(read);
  }
  reads_.clear();
  if (answered_) {
    const std::uint64_t one = 1;
    // Non-blocking; a full counter (never, in practice) still leaves the fd readable.
    [[maybe_unused]] const ssize_t written = ::write(wakeup_fd_, &one, sizeof one);
    answered_ = false;
  }
}

}  // namespace hilemu::hil::control
