#pragma once
// Notices to log lines, off the real-time thread and rate-limited: the session publishes notices
// into a bounded lock-free queue (never blocking, never allocating; a full queue drops and counts);
// a low-priority thread formats them with spdlog. Per kind and message at most `burst` lines per
// `interval` are printed, the rest are counted and summarised ("... and 412 more in the last
// 1.0 s"), so a flood of bad frames costs a few lines per second, while the counters (status frame,
// exit summary) still count every one.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <tuple>

#include <boost/lockfree/spsc_queue.hpp>

#include "hil/notice.hpp"

namespace spdlog {
class logger;
}

namespace hilemu::hil {

// The log text of a notice (the mapping gives the names of messages, signals and buses).
std::string describe(const Notice& notice, const SignalMapping& mapping);

class NoticeLog final : public NoticeSink {
 public:
  NoticeLog(const SignalMapping& mapping, std::shared_ptr<spdlog::logger> logger, std::size_t capacity = 1024,
            std::chrono::milliseconds interval = std::chrono::seconds(1), std::size_t burst = 3);
  ~NoticeLog() override;
  NoticeLog(const NoticeLog&) = delete;
  NoticeLog& operator=(const NoticeLog&) = delete;

  // The publishing thread (one only).
  void publish(const Notice& notice) noexcept override;

  // Starts the logging thread; without it, call flush() to log what is queued.
  void start();
  // Logs everything queued and every pending summary (stops the thread first).
  void stop();
  void flush();
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  using Key = std::tuple<NoticeKind, std::int32_t, std::int32_t>;
  struct Window {
    std::chrono::steady_clock::time_point start;
    std::uint64_t printed = 0;
    std::uint64_t suppressed = 0;
  };

  void drain(bool final);
  void log(const Notice& notice);
  void summarise(const Key& key, Window& window);

  const SignalMapping& mapping_;
  std::shared_ptr<spdlog::logger> logger_;
  std::chrono::milliseconds interval_;
  std::size_t burst_;
  boost::lockfree::spsc_queue<Notice> queue_;
  std::atomic<std::uint64_t> dropped_{0};
  std::map<Key, Window> windows_;  // logging thread only
  std::mutex mutex_;               // wakes the thread for stop()
  std::condition_variable wake_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace hilemu::hil
