#pragma once
// Helpers for the tests of the application core: the shipped database and mapping, input frames
// encoded the way an ECU encodes them (values, alive counter, CRC), decoding of output frames.

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dbc/database.hpp"
#include "hil/mapping_file.hpp"
#include "hil/notice.hpp"
#include "hil/session.hpp"

namespace hilemu::hil::testing {

const dbc::Database& vehicle_database();
const SignalMapping& vehicle_mapping();
std::string source_path(const std::string& relative);

// A session on the shipped database and mapping (semar_t two-track unless told otherwise).
std::unique_ptr<Session> make_session(double initial_speed = 0.0, double step = 0.001, NoticeSink* notices = nullptr,
                                      const SignalMapping* mapping = nullptr, const std::string& preset = "semar_t");

// An ECU's frame of `message`: physical values by signal name, counter and CRC as the mapping says.
Frame input_frame(const std::string& message, const std::map<std::string, double>& values, std::uint64_t counter,
                  const SignalMapping* mapping = nullptr);

// The physical value of `signal` in `frame` (a frame of `message`).
double decoded(const Frame& frame, const std::string& message, const std::string& signal);

// Every output frame with this id among `frames`.
std::vector<Frame> frames_with_id(const std::vector<Frame>& frames, std::uint32_t id);
// The frames of sent frames, without their bus and time.
std::vector<Frame> frames_of(std::span<const can::TimedFrame> sent);

// Collects notices (tests only: allocates).
class NoticeCollector final : public NoticeSink {
 public:
  void publish(const Notice& notice) noexcept override { notices.push_back(notice); }
  std::size_t count(NoticeKind kind) const;
  std::vector<Notice> notices;
};

// Counts without allocating (for the allocation test).
class CountingSink final : public NoticeSink {
 public:
  void publish(const Notice&) noexcept override { ++count; }
  std::uint64_t count = 0;
};

}  // namespace hilemu::hil::testing
