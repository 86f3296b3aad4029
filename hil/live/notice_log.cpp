#include "hil/live/notice_log.hpp"

#include <spdlog/spdlog.h>

#include "hil/signal_mapping.hpp"

namespace hilemu::hil {
namespace {

spdlog::level::level_enum level_of(NoticeKind kind) {
  switch (kind) {
    case NoticeKind::input_received:
      return spdlog::level::info;
    case NoticeKind::unknown_id:
      return spdlog::level::info;  // other traffic on a shared bus is normal
    default:
      return spdlog::level::warn;
  }
}

}  // namespace

NoticeLog::NoticeLog(const SignalMapping& mapping, std::shared_ptr<spdlog::logger> logger, std::size_t capacity,
                     std::chrono::milliseconds interval, std::size_t burst)
    : mapping_(mapping),
      logger_(logger ? std::move(logger) : spdlog::default_logger()),
      interval_(interval),
      burst_(burst),
      queue_(capacity) {}

NoticeLog::~NoticeLog() { stop(); }

void NoticeLog::publish(const Notice& notice) noexcept {
  if (!queue_.push(notice)) dropped_.fetch_add(1, std::memory_order_relaxed);
}

void NoticeLog::start() {
  if (thread_.joinable()) return;
  stopping_ = false;
  thread_ = std::thread([this] {
    std::unique_lock lock(mutex_);
    while (!stopping_) {
      wake_.wait_for(lock, std::chrono::milliseconds(50));
      lock.unlock();
      drain(false);
      lock.lock();
    }
  });
}

void NoticeLog::stop() {
  if (thread_.joinable()) {
    {
      std::lock_guard lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  drain(true);
}

void NoticeLog::flush() { drain(false); }

void NoticeLog::drain(bool final) {
  Notice notice;
  while (queue_.pop(notice)) log(notice);
  const auto now = std::chrono::steady_clock::now();
  for (auto& [key, window] : windows_) {
    if (final || now - window.start >= interval_) summarise(key, window);
  }
  if (final) {
    const std::uint64_t lost = dropped_.exchange(0);
    if (lost > 0) logger_->warn("{} notices were not logged (the log queue was full); the counters include them", lost);
  }
}

void NoticeLog::log(const Notice& notice) {
  const Key key{notice.kind, notice.input, notice.output};
  const auto now = std::chrono::steady_clock::now();
  auto [entry, inserted] = windows_.try_emplace(key, Window{now, 0, 0});
  Window& window = entry->second;
  if (!inserted && now - window.start >= interval_) summarise(key, window);
  if (window.printed < burst_) {
    ++window.printed;
    logger_->log(level_of(notice.kind), "{}", describe(notice, mapping_));
  } else {
    ++window.suppressed;
  }
}

void NoticeLog::summarise(const Key& key, Window& window) {
  if (window.suppressed > 0) {
    Notice example;
    example.kind = std::get<0>(key);
    example.input = std::get<1>(key);
    example.output = std::get<2>(key);
    const auto seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - window.start).count();
    const InputMapping* input = example.input >= 0 ? &mapping_.inputs[example.input] : nullptr;
    const OutputMapping* output = example.output >= 0 ? &mapping_.outputs[example.output] : nullptr;
    logger_->log(level_of(example.kind), "... and {} more '{}' for {} in the last {:.1f} s (not logged one by one)",
                 window.suppressed, to_string(example.kind),
                 input    ? input->name
                 : output ? output->name
                          : std::string("any id"),
                 seconds);
  }
  window = Window{std::chrono::steady_clock::now(), 0, 0};
}

}  // namespace hilemu::hil
