#include "can/blf_log.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <optional>

#include "can/civil_time.hpp"
#include "can/vector_channels.hpp"

namespace hilemu::can {

namespace {

// Object types (Vector's binlog_objects.h numbering).
enum ObjectType : std::uint32_t {
  can_message = 1,
  can_error = 2,
  log_container = 10,
  app_text = 65,
  can_error_ext = 73,
  can_message2 = 86,
  can_fd_message = 100,
  can_fd_message_64 = 101,
};

constexpr std::size_t file_header_read = 72;     // the fields up to the stop date
constexpr std::uint32_t file_header_size = 144;  // what Vector's tools and hilemu write
constexpr std::size_t base_header_size = 16;     // "LOBJ", header size, version, object size, type
constexpr std::size_t v1_header_size = 32;
constexpr std::size_t v2_header_size = 40;
constexpr std::size_t container_header_size = 16;  // method, reserved, inflated size, reserved
constexpr std::size_t container_target = 128 * 1024;
constexpr std::uint32_t time_ten_microseconds = 1;
constexpr std::uint32_t time_nanoseconds = 2;
constexpr std::uint32_t extended_id_flag = 0x80000000U;
constexpr std::uint16_t error_ext_transmit = 0x40;  // CAN_ERROR_EXT flagsExt bit 6: a transmit error
constexpr unsigned max_channel_number = 65535;
constexpr unsigned max_fd_channel_number = 255;  // CAN_FD_MESSAGE_64's channel is one byte
constexpr std::string_view hilemu_prefix = "hilemu: ";
// After it, a frame may be earlier than the one before: the order of the log hilemu was given (a
// recording's input.log: each bus's frames as the loop took them), which a replay needs as it is. For
// other readers, which may expect time order; hilemu's reads every BLF in file order (python-can's
// writer puts several buses' frames in the order they came, times going back).
constexpr std::string_view times_may_go_back_text = "times may go back";
// After it, a CAN_ERROR_EXT's id field holds SocketCAN error classes and its data the error's 8 bytes,
// as hilemu writes them. Vector's tools put there the id and data of the frame that failed: without
// the declaration an error frame is read as a plain bus error (class 0x80), as asc2log reads one.
constexpr std::string_view socketcan_errors_text = "error frames as SocketCAN";
constexpr std::uint64_t zlib_max_ratio = 1032;  // deflate expands a byte to at most this many

std::uint16_t u16(const std::uint8_t* at) { return static_cast<std::uint16_t>(at[0] | (at[1] << 8)); }
std::uint32_t u32(const std::uint8_t* at) {
  return static_cast<std::uint32_t>(at[0]) | (static_cast<std::uint32_t>(at[1]) << 8) |
         (static_cast<std::uint32_t>(at[2]) << 16) | (static_cast<std::uint32_t>(at[3]) << 24);
}
std::uint64_t u64(const std::uint8_t* at) { return u32(at) | (static_cast<std::uint64_t>(u32(at + 4)) << 32); }

void put16(std::uint8_t* at, std::uint32_t value) {
  at[0] = static_cast<std::uint8_t>(value);
  at[1] = static_cast<std::uint8_t>(value >> 8);
}
void put32(std::uint8_t* at, std::uint32_t value) {
  put16(at, value & 0xFFFF);
  put16(at + 2, value >> 16);
}
void put64(std::uint8_t* at, std::uint64_t value) {
  put32(at, static_cast<std::uint32_t>(value));
  put32(at + 4, static_cast<std::uint32_t>(value >> 32));
}

std::size_t length_of_dlc(unsigned dlc, bool fd) {
  static constexpr std::array<std::uint8_t, 16> lengths = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  if (!fd) return dlc > 8 ? 8 : dlc;
  return lengths[dlc & 15];
}

unsigned dlc_of_length(std::size_t length) {
  static constexpr std::array<std::uint8_t, 7> lengths = {12, 16, 20, 24, 32, 48, 64};
  if (length <= 8) return static_cast<unsigned>(length);
  for (unsigned i = 0; i < lengths.size(); ++i) {
    if (lengths[i] == length) return 9 + i;
  }
  return 15;
}

std::string hex32(std::uint32_t value) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%08X", value);
  return text;
}

class BlfLogReader final : public FrameLogReader {
 public:
  BlfLogReader(std::istream& input, std::string source, FrameLogReadOptions options)
      : FrameLogReader(std::move(source), std::move(options)), input_(input) {}

 protected:
  bool read(FrameLogRecord& record) override {
    if (!started_) read_file_header();
    for (;;) {
      skip_padding();
      const std::size_t available = inner_.size() - position_;
      if (padding_ == 0 && available >= base_header_size) {
        const std::uint8_t* at = inner_.data() + position_;
        const std::uint32_t size = u32(at + 8);
        check_object_header(at, size);
        if (available >= size) {
          record.location.byte_offset = origin_of(position_);
          object(record, at, size);
          position_ += size;
          padding_ = size % 4;
          return true;
        }
      }
      const Pulled pulled = pull(record);
      if (pulled == Pulled::skipped) return true;
      if (pulled == Pulled::end) {
        if (inner_.size() != position_) {
          throw broken(origin_of(position_), "truncated object: the log ends inside it (" +
                                                 std::to_string(inner_.size() - position_) + " bytes of it are there)");
        }
        return false;
      }
    }
  }

 private:
  enum class Pulled : std::uint8_t { data, end, skipped };

  FrameLogError broken(std::uint64_t offset, std::string reason) const {
    return FrameLogError(source(), FrameLogLocation{.byte_offset = offset}, std::move(reason));
  }

  // Reads exactly `count` bytes (false: the file ended first; `got` says how many came).
  bool read_bytes(std::uint8_t* into, std::size_t count, std::size_t& got) {
    input_.read(reinterpret_cast<char*>(into), static_cast<std::streamsize>(count));
    got = static_cast<std::size_t>(input_.gcount());
    file_offset_ += got;
    return got == count;
  }

  void read_file_header() {
    started_ = true;
    std::array<std::uint8_t, file_header_read> header{};
    std::size_t got = 0;
    const bool complete = read_bytes(header.data(), header.size(), got);
    if (got < 4 || std::memcmp(header.data(), "LOGG", 4) != 0) {
      throw broken(0, "wrong signature: a BLF file starts with 'LOGG'");
    }
    if (!complete) throw broken(0, "truncated file header: " + std::to_string(got) + " of 72 bytes");
    const std::uint32_t size = u32(header.data() + 4);
    if (size < file_header_read || size > 65536) {
      throw broken(4, "file header size " + std::to_string(size) + " is not 72..65536 bytes");
    }
    std::array<std::uint8_t, 1024> rest{};
    for (std::size_t left = size - file_header_read; left > 0;) {
      const std::size_t chunk = std::min(left, rest.size());
      if (!read_bytes(rest.data(), chunk, got)) throw broken(file_offset_, "truncated file header");
      left -= chunk;
    }
    const std::uint8_t* date = header.data() + 40;  // SYSTEMTIME: year, month, weekday, day, h, m, s, ms
    if (u16(date) != 0) {
      const CivilTime time{.year = u16(date),
                           .month = u16(date + 2),
                           .day = u16(date + 6),
                           .hour = u16(date + 8),
                           .minute = u16(date + 10),
                           .second = u16(date + 12),
                           .millisecond = u16(date + 14)};
      const std::optional<std::int64_t> start = nanoseconds_from_civil(time);
      if (!start) throw broken(40, "the start date in the file header is not a date");
      start_ = *start;
    }
  }

  void check_object_header(const std::uint8_t* at, std::uint32_t size) const {
    const std::uint64_t offset = origin_of(static_cast<std::size_t>(at - inner_.data()));
    if (std::memcmp(at, "LOBJ", 4) != 0) throw broken(offset, "wrong signature: an object starts with 'LOBJ'");
    const std::uint16_t header_size = u16(at + 4);
    if (size < base_header_size || size < header_size) {
      throw broken(offset, "object size " + std::to_string(size) + " is smaller than its header");
    }
    if (size > blf_max_container_bytes) {
      throw broken(offset, "object size " + std::to_string(size) + " is over the limit of " +
                               std::to_string(blf_max_container_bytes) + " bytes");
    }
  }

  // The padding after an object (its size % 4 bytes, as Vector's tools write it), wherever it lies.
  void skip_padding() {
    const std::size_t here = std::min<std::size_t>(padding_, inner_.size() - position_);
    position_ += here;
    padding_ -= here;
  }

  // The file offset of the container (or top-level object) that inner_[index] came from.
  std::uint64_t origin_of(std::size_t index) const {
    std::uint64_t offset = 0;
    for (const Chunk& chunk : chunks_) {
      if (chunk.begin <= index) offset = chunk.file_offset;
    }
    return offset;
  }

  // The next object of the file into inner_: a container's inflated bytes, or a top-level object.
  Pulled pull(FrameLogRecord& record) {
    // What was parsed goes; what is left (part of an object) moves to the front.
    inner_.erase(inner_.begin(), inner_.begin() + static_cast<std::ptrdiff_t>(position_));
    for (Chunk& chunk : chunks_) chunk.begin = chunk.begin >= position_ ? chunk.begin - position_ : 0;
    while (chunks_.size() > 1 && chunks_[1].begin == 0) chunks_.erase(chunks_.begin());
    position_ = 0;

    const std::uint64_t offset = file_offset_;
    std::array<std::uint8_t, base_header_size> header{};
    std::size_t got = 0;
    if (!read_bytes(header.data(), header.size(), got)) {
      if (got == 0) return Pulled::end;
      throw broken(offset, "truncated object: " + std::to_string(got) + " bytes of its 16-byte header");
    }
    if (std::memcmp(header.data(), "LOBJ", 4) != 0) {
      throw broken(offset, "wrong signature: an object starts with 'LOBJ'");
    }
    const std::uint32_t size = u32(header.data() + 8);
    const std::uint32_t type = u32(header.data() + 12);
    if (size < base_header_size || size < u16(header.data() + 4)) {
      throw broken(offset, "object size " + std::to_string(size) + " is smaller than its header");
    }
    const std::size_t body = size - base_header_size;
    if (body > blf_max_container_bytes) {
      throw broken(offset, "object size " + std::to_string(size) + " is over the limit of " +
                               std::to_string(blf_max_container_bytes) + " bytes");
    }
    if (type != log_container) {
      const std::size_t begin = inner_.size();
      inner_.resize(begin + size);
      std::memcpy(inner_.data() + begin, header.data(), header.size());
      if (!read_bytes(inner_.data() + begin + base_header_size, body, got)) {
        throw broken(offset, "object size past the end: " + std::to_string(size) + " bytes declared, the file ends " +
                                 std::to_string(base_header_size + got) + " bytes into it");
      }
      chunks_.push_back({begin, offset});
      skip_file_padding(size);
      return Pulled::data;
    }
    compressed_.resize(body);
    if (!read_bytes(compressed_.data(), body, got)) {
      throw broken(offset, "object size past the end: a container of " + std::to_string(size) +
                               " bytes declared, the file ends " + std::to_string(base_header_size + got) +
                               " bytes into it");
    }
    skip_file_padding(size);
    if (body < container_header_size) {
      return skip_container(record, offset, "container of " + std::to_string(size) + " bytes has no container header");
    }
    const std::uint16_t method = u16(compressed_.data());
    const std::uint32_t inflated = u32(compressed_.data() + 8);
    const std::size_t deflated = body - container_header_size;
    if (inflated > blf_max_container_bytes) {
      return skip_container(record, offset,
                            "container inflates to " + std::to_string(inflated) + " bytes, over the limit of " +
                                std::to_string(blf_max_container_bytes));
    }
    const std::size_t begin = inner_.size();
    if (method == 0) {
      inner_.insert(inner_.end(), compressed_.begin() + container_header_size, compressed_.end());
    } else if (method == 2) {
      if (inflated > deflated * zlib_max_ratio + 64) {
        return skip_container(
            record, offset,
            "bad zlib stream: " + std::to_string(deflated) + " bytes cannot inflate to " + std::to_string(inflated));
      }
      inner_.resize(begin + inflated);
      uLongf produced = inflated;
      uLong consumed = static_cast<uLong>(deflated);
      const int status =
          uncompress2(inner_.data() + begin, &produced, compressed_.data() + container_header_size, &consumed);
      if (status != Z_OK || produced != inflated) {
        inner_.resize(begin);
        return skip_container(
            record, offset,
            std::string("bad zlib stream: ") +
                (status == Z_OK ? "it inflates to " + std::to_string(produced) + " bytes, the container says " +
                                      std::to_string(inflated)
                 : status == Z_BUF_ERROR ? "it inflates to more than the container says, or is cut short"
                                         : "zlib error " + std::to_string(status)));
      }
    } else {
      return skip_container(record, offset, "unknown compression method " + std::to_string(method));
    }
    chunks_.push_back({begin, offset});
    return Pulled::data;
  }

  void skip_file_padding(std::uint32_t size) {
    std::array<std::uint8_t, 4> padding{};
    std::size_t got = 0;
    read_bytes(padding.data(), size % 4, got);  // missing padding at the end of the file is fine
  }

  // A container that cannot be read: its bytes are lost, and an object begun before it with them.
  Pulled skip_container(FrameLogRecord& record, std::uint64_t offset, std::string problem) {
    inner_.clear();
    chunks_.clear();
    position_ = 0;
    padding_ = 0;
    record.kind = FrameLogRecordKind::skipped;
    record.location.byte_offset = offset;
    record.problem = std::move(problem);
    return Pulled::skipped;
  }

  static void skip(FrameLogRecord& record, std::string problem) {
    record.kind = FrameLogRecordKind::skipped;
    record.problem = std::move(problem);
  }

  // One whole object of `size` bytes at `at`.
  void object(FrameLogRecord& record, const std::uint8_t* at, std::uint32_t size) {
    record.kind = FrameLogRecordKind::other;
    const std::uint32_t type = u32(at + 12);
    const std::uint16_t header_size = u16(at + 4);
    const std::uint16_t version = u16(at + 6);
    switch (type) {
      case can_message:
      case can_message2:
      case can_fd_message:
      case can_fd_message_64:
      case can_error:
      case can_error_ext:
      case app_text:
        break;
      default:
        return;  // an object type this reader does not read: counted as other
    }
    if (!((version == 1 && header_size >= v1_header_size) || (version == 2 && header_size >= v2_header_size))) {
      skip(record, "object header version " + std::to_string(version) + " of " + std::to_string(header_size) +
                       " bytes is not one this reader knows (1: 32 bytes, 2: 40 bytes)");
      return;
    }
    const std::uint8_t* body = at + header_size;
    const std::size_t length = size - header_size;
    if (type == app_text) {
      text(record, body, length);
      return;
    }
    const std::uint32_t flags = u32(at + 16);
    const std::uint64_t stamp = u64(at + 24);
    std::uint64_t unit = 0;
    if (flags == time_nanoseconds) unit = 1;
    if (flags == time_ten_microseconds) unit = 10'000;
    if (unit == 0) {
      skip(record, "time stamp unit flags " + hex32(flags) + " are neither 1 (10 us) nor 2 (1 ns)");
      return;
    }
    const auto limit =
        static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max() - std::max<std::int64_t>(start_, 0));
    if (stamp > limit / unit) {
      skip(record, "time stamp past 2262-04-11, beyond 64-bit nanoseconds");
      return;
    }
    FrameLogEntry& entry = record.entry;
    entry = FrameLogEntry{};
    TimedFrame& timed = entry.timed_frame;
    timed.timestamp_source = TimestampSource::log;
    timed.time = std::chrono::nanoseconds(start_ + static_cast<std::int64_t>(stamp * unit));
    entry.time_known = true;
    const auto too_short = [&](std::size_t needed) {
      if (length >= needed) return false;
      skip(record, "object type " + std::to_string(type) + " has " + std::to_string(length) +
                       " bytes after its header, " + "fewer than the " + std::to_string(needed) + " it needs");
      return true;
    };
    Frame& frame = timed.frame;
    unsigned channel = 0;
    switch (type) {
      case can_message:
      case can_message2: {
        if (too_short(16)) return;
        channel = u16(body);
        const std::uint8_t message_flags = body[2];
        const unsigned dlc = body[3];
        if (dlc > 15) {
          skip(record, "DLC " + std::to_string(dlc) + " is over 15");
          return;
        }
        if (!id(record, u32(body + 4))) return;
        frame.remote = (message_flags & 0x80) != 0;
        frame.length = static_cast<std::uint8_t>(length_of_dlc(dlc, false));
        if (dlc > 8) entry.classic_dlc = static_cast<std::uint8_t>(dlc);
        if (!frame.remote) std::memcpy(frame.data.data(), body + 8, frame.length);
        timed.direction = (message_flags & 0x01) != 0 ? Direction::transmit : Direction::receive;
        break;
      }
      case can_fd_message: {
        if (too_short(84)) return;
        channel = u16(body);
        const std::uint8_t message_flags = body[2];
        const unsigned dlc = body[3];
        const std::uint8_t fd_flags = body[13];
        const unsigned valid = body[14];
        if (!id(record, u32(body + 4)) || !payload(record, dlc, valid, (fd_flags & 0x01) != 0, body + 20)) return;
        frame.remote = !frame.fd && (message_flags & 0x80) != 0;
        if (frame.remote) frame.data = {};  // a remote request carries no data
        frame.bitrate_switch = frame.fd && (fd_flags & 0x02) != 0;
        timed.error_state_indicator = frame.fd && (fd_flags & 0x04) != 0;
        timed.direction = (message_flags & 0x01) != 0 ? Direction::transmit : Direction::receive;
        break;
      }
      case can_fd_message_64: {
        if (too_short(40)) return;
        channel = body[0];
        const unsigned dlc = body[1];
        const unsigned valid = body[2];
        const std::uint32_t fd_flags = u32(body + 12);
        if (too_short(40 + valid)) return;
        if (!id(record, u32(body + 4)) || !payload(record, dlc, valid, (fd_flags & 0x1000) != 0, body + 40)) return;
        frame.remote = !frame.fd && (fd_flags & 0x0010) != 0;
        if (frame.remote) frame.data = {};
        frame.bitrate_switch = frame.fd && (fd_flags & 0x2000) != 0;
        timed.error_state_indicator = frame.fd && (fd_flags & 0x4000) != 0;
        timed.direction = body[34] != 0 ? Direction::transmit : Direction::receive;
        break;
      }
      case can_error: {
        if (too_short(4)) return;
        channel = u16(body);
        error_frame(entry, 0x80, nullptr);
        timed.direction = Direction::receive;
        break;
      }
      case can_error_ext: {
        if (too_short(32)) return;
        channel = u16(body);
        if (socketcan_errors_) {
          error_frame(entry, u32(body + 16) & 0x1FFFFFFFU, body + 24);
        } else {
          error_frame(entry, 0x80, nullptr);
        }
        timed.direction = (u16(body + 20) & error_ext_transmit) != 0 ? Direction::transmit : Direction::receive;
        break;
      }
      default:
        return;
    }
    if (direction_unknown_) timed.direction = Direction::unknown;
    const auto named = names_.find(channel);
    entry.channel_name = named != names_.end() ? named->second : std::to_string(channel);
    record.kind = FrameLogRecordKind::frame;
  }

  bool id(FrameLogRecord& record, std::uint32_t raw) {
    Frame& frame = record.entry.timed_frame.frame;
    frame.extended = (raw & extended_id_flag) != 0;
    frame.id = raw & ~extended_id_flag;
    if (frame.id > (frame.extended ? 0x1FFFFFFFU : 0x7FFU)) {
      skip(record, "id " + hex32(raw) + " is beyond its " + (frame.extended ? "29" : "11") + " bits");
      return false;
    }
    return true;
  }

  bool payload(FrameLogRecord& record, unsigned dlc, unsigned valid, bool fd, const std::uint8_t* data) {
    FrameLogEntry& entry = record.entry;
    Frame& frame = entry.timed_frame.frame;
    if (dlc > 15) {
      skip(record, "DLC " + std::to_string(dlc) + " is over 15");
      return false;
    }
    frame.fd = fd;
    const std::size_t length = length_of_dlc(dlc, fd);
    if (valid < length && !(!fd && valid == 0)) {
      skip(record, "DLC " + std::to_string(dlc) + " gives " + std::to_string(length) + " bytes, only " +
                       std::to_string(valid) + " are valid");
      return false;
    }
    frame.length = static_cast<std::uint8_t>(length);
    if (!fd && dlc > 8) entry.classic_dlc = static_cast<std::uint8_t>(dlc);
    std::memcpy(frame.data.data(), data, std::min<std::size_t>(length, valid));
    return true;
  }

  static void error_frame(FrameLogEntry& entry, std::uint32_t classes, const std::uint8_t* data) {
    entry.timed_frame.error_frame = true;
    Frame& frame = entry.timed_frame.frame;
    frame.extended = true;  // as candump's reader gives an error frame
    frame.id = classes;
    frame.length = 8;
    if (data != nullptr) std::memcpy(frame.data.data(), data, 8);
  }

  // APP_TEXT: source, reserved, text length, reserved, text. hilemu's declarations are read.
  void text(FrameLogRecord& record, const std::uint8_t* body, std::size_t length) {
    if (length < 16) return;
    const std::uint32_t text_length = u32(body + 8);
    if (text_length > length - 16) {
      skip(record, "APP_TEXT text length past the object's end");
      return;
    }
    std::string_view text(reinterpret_cast<const char*>(body + 16), text_length);
    if (!text.starts_with(hilemu_prefix)) return;
    text.remove_prefix(hilemu_prefix.size());
    if (text == "direction unknown") {
      direction_unknown_ = true;
    } else if (text == "direction known") {
      direction_unknown_ = false;
    } else if (text == times_may_go_back_text) {
      // every BLF is read in file order
    } else if (text == socketcan_errors_text) {
      socketcan_errors_ = true;
    } else if (text.starts_with("channel ")) {
      text.remove_prefix(8);
      const std::size_t is = text.find(" is ");
      const auto number = plain_channel_number(text.substr(0, is), max_channel_number);
      const std::string_view name = is == std::string_view::npos ? std::string_view{} : text.substr(is + 4);
      if (!number || name.empty() || name.find_first_of(" \t\r\n") != std::string_view::npos) {
        {
          skip(record, "expected 'hilemu: channel N is NAME' (N 1..65535, NAME one word)");
          return;
        }
      }
      if (names_.size() >= ChannelNames::max_channels && !names_.contains(*number)) {
        {
          skip(record, "more than " + std::to_string(ChannelNames::max_channels) + " channel names");
          return;
        }
      }
      names_[*number] = std::string(name);
    }
  }

  struct Chunk {
    std::size_t begin;          // index in inner_
    std::uint64_t file_offset;  // of its container (or top-level object)
  };

  std::istream& input_;
  bool started_ = false;
  std::uint64_t file_offset_ = 0;
  std::vector<std::uint8_t> inner_;  // inflated bytes; [position_, size) not yet read
  std::size_t position_ = 0;
  std::size_t padding_ = 0;  // padding bytes still to pass over before the next object
  std::vector<Chunk> chunks_;
  std::vector<std::uint8_t> compressed_;
  std::int64_t start_ = 0;
  bool direction_unknown_ = false;
  bool socketcan_errors_ = false;  // hilemu declared its CAN_ERROR_EXT objects (socketcan_errors_text)
  std::map<unsigned, std::string> names_;
};

class BlfLogWriter final : public FrameLogWriter {
 public:
  BlfLogWriter(std::ostream& output, std::string destination, FrameLogWriteOptions options)
      : FrameLogWriter(std::move(destination), std::move(options)), output_(output) {
    objects_.reserve(container_target + 512);
  }
  ~BlfLogWriter() override {
    if (!closed_) {
      try {
        close();
      } catch (const FrameLogError&) {
      }
    }
  }

  void flush() override {
    write_container();
    output_.flush();
    check();
  }

  void close() override {
    if (closed_) return;
    closed_ = true;
    write_container();
    if (!started_) start(0);
    const std::streampos end = output_.tellp();
    if (end != std::streampos(-1)) {
      file_size_ = static_cast<std::uint64_t>(end);
      output_.seekp(0);
      write_header();
      output_.seekp(end);
    }
    output_.flush();
    check();
  }

 protected:
  void write_entry(const FrameLogEntry& entry, std::string_view channel_name) override {
    if (closed_) throw output_error("written to after close()");
    const TimedFrame& timed = entry.timed_frame;
    const Frame& frame = timed.frame;
    if (!entry.time_known) throw output_error("a BLF object needs a time stamp: this entry has none");
    if (const std::string invalid = invalid_frame(entry); !invalid.empty()) throw output_error(invalid);
    const std::int64_t time = timed.time.count();
    if (!started_ && (!earliest_ || time < *earliest_)) {
      if (!nanoseconds_from_civil(civil_from_nanoseconds(floor_millisecond(time)))) {
        throw output_error("time stamp before year 1: a BLF header cannot carry it");
      }
    }
    if (started_ && time < start_) {
      throw output_error("time " + std::to_string(time) + " ns is before the log's start " + std::to_string(start_) +
                         " ns (the earliest time of its first container): a BLF object's time cannot be negative");
    }
    // Until the first container is written, times are absolute; it then fixes the start and makes them offsets.
    const std::uint64_t offset = static_cast<std::uint64_t>(time) - static_cast<std::uint64_t>(started_ ? start_ : 0);
    const unsigned channel = channel_number(channel_name, timed.channel, frame.fd && !timed.error_frame, offset);
    const bool unknown = timed.direction == Direction::unknown;
    if (unknown != direction_unknown_) {
      direction_unknown_ = unknown;
      add_text(unknown ? "hilemu: direction unknown" : "hilemu: direction known", offset);
    }
    if (latest_ && time < last_ && !times_may_go_back_) {
      times_may_go_back_ = true;
      add_text(std::string(hilemu_prefix) + std::string(times_may_go_back_text), offset);
    }
    if (!started_ && (!earliest_ || time < *earliest_)) earliest_ = time;
    if (!latest_ || time > *latest_) latest_ = time;
    last_ = time;
    const bool transmit = timed.direction == Direction::transmit;
    if (timed.error_frame) {
      if (!socketcan_errors_) {
        socketcan_errors_ = true;
        add_text(std::string(hilemu_prefix) + std::string(socketcan_errors_text), offset);
      }
      std::uint8_t* body = add_object(can_error_ext, 32, offset);
      put16(body, channel);
      body[10] = 8;  // DLC
      put32(body + 16, frame.id | extended_id_flag);
      put16(body + 20, transmit ? error_ext_transmit : 0U);
      std::memcpy(body + 24, frame.data.data(), 8);
    } else if (frame.fd) {
      std::uint8_t* body = add_object(can_fd_message_64, 40 + frame.length, offset);
      body[0] = static_cast<std::uint8_t>(channel);
      body[1] = static_cast<std::uint8_t>(dlc_of_length(frame.length));
      body[2] = frame.length;
      put32(body + 4, frame.id | (frame.extended ? extended_id_flag : 0));
      put32(body + 12, 0x1000U | (frame.bitrate_switch ? 0x2000U : 0) | (timed.error_state_indicator ? 0x4000U : 0));
      body[34] = transmit ? 1 : 0;
      std::memcpy(body + 40, frame.data.data(), frame.length);
    } else {
      std::uint8_t* body = add_object(can_message, 16, offset);
      put16(body, channel);
      body[2] = static_cast<std::uint8_t>((transmit ? 0x01 : 0) | (frame.remote ? 0x80 : 0));
      body[3] = static_cast<std::uint8_t>(entry.classic_dlc != 0 ? entry.classic_dlc : frame.length);
      put32(body + 4, frame.id | (frame.extended ? extended_id_flag : 0));
      if (!frame.remote) std::memcpy(body + 8, frame.data.data(), frame.length);
    }
    if (objects_.size() >= container_target) write_container();
  }

 private:
  static std::string invalid_frame(const FrameLogEntry& entry) {
    const Frame& frame = entry.timed_frame.frame;
    if (frame.extended ? frame.id > 0x1FFFFFFFU : frame.id > 0x7FFU) return "the id is beyond its 11 or 29 bits";
    if (frame.fd && frame.remote) return "a CAN FD frame cannot be a remote request";
    if (frame.fd ? !is_valid_fd_length(frame.length) : frame.length > Frame::max_classic_length) {
      return std::to_string(frame.length) + " bytes is not a payload length";
    }
    if (entry.timed_frame.error_frame && (frame.fd || frame.remote || frame.length != 8)) {
      return "an error frame is a classic frame of 8 bytes";
    }
    if (entry.classic_dlc != 0 && (entry.classic_dlc < 9 || entry.classic_dlc > 15 || frame.fd || frame.length != 8)) {
      return "a DLC of 9..15 needs a classic frame of 8 bytes";
    }
    return {};
  }

  unsigned channel_number(std::string_view name, Channel index, bool fd, std::uint64_t offset) {
    if (name.find_first_of(" \t\r\n") != std::string_view::npos) {
      throw output_error("channel name '" + std::string(name) + "' holds a space: hilemu's APP_TEXT cannot carry it");
    }
    const auto assigned = numbers_.assign(name, index);
    if (!assigned) throw output_error("more than " + std::to_string(ChannelNames::max_channels) + " channels");
    if (fd && assigned->number > max_fd_channel_number) {
      throw output_error("channel " + std::to_string(assigned->number) + " of a CAN FD frame: BLF's is one byte");
    }
    if (assigned->declare)
      add_text("hilemu: channel " + std::to_string(assigned->number) + " is " + std::string(name), offset);
    return assigned->number;
  }

  // Appends an object with a version 1 header (ns times) and `body` zero bytes; returns the body.
  std::uint8_t* add_object(std::uint32_t type, std::size_t body, std::uint64_t offset) {
    const std::size_t size = v1_header_size + body;
    const std::size_t begin = objects_.size();
    objects_.resize(begin + size + size % 4);
    std::uint8_t* at = objects_.data() + begin;
    std::memset(at, 0, size + size % 4);
    std::memcpy(at, "LOBJ", 4);
    put16(at + 4, v1_header_size);
    put16(at + 6, 1);
    put32(at + 8, static_cast<std::uint32_t>(size));
    put32(at + 12, type);
    put32(at + 16, time_nanoseconds);
    put64(at + 24, offset);
    ++object_count_;
    return at + v1_header_size;
  }

  void add_text(const std::string& text, std::uint64_t offset) {
    std::uint8_t* body = add_object(app_text, 16 + text.size(), offset);
    put32(body + 8, static_cast<std::uint32_t>(text.size()));
    std::memcpy(body + 16, text.data(), text.size());
  }

  static std::int64_t floor_millisecond(std::int64_t time) {
    constexpr std::int64_t millisecond = 1'000'000;
    return time - ((time % millisecond) + millisecond) % millisecond;
  }

  // The first container: the start is its earliest time's millisecond; its objects' absolute times
  // become offsets from it.
  void start_with_first_container() {
    start(earliest_ ? floor_millisecond(*earliest_) : 0);
    for (std::size_t at = 0; at + v1_header_size <= objects_.size();) {
      std::uint8_t* object = objects_.data() + at;
      put64(object + 24, u64(object + 24) - static_cast<std::uint64_t>(start_));
      const std::uint32_t size = u32(object + 8);
      at += size + size % 4;
    }
  }

  void write_container() {
    if (objects_.empty()) return;
    if (!started_) start_with_first_container();
    uLongf deflated = compressBound(static_cast<uLong>(objects_.size()));
    compressed_.resize(base_header_size + container_header_size + deflated);
    const int status = compress2(compressed_.data() + base_header_size + container_header_size, &deflated,
                                 objects_.data(), static_cast<uLong>(objects_.size()), Z_BEST_SPEED);
    if (status != Z_OK)
      throw output_error("zlib could not compress a container (error " + std::to_string(status) + ")");
    const std::size_t size = base_header_size + container_header_size + deflated;
    compressed_.resize(size + size % 4);
    std::uint8_t* at = compressed_.data();
    std::memset(at, 0, base_header_size + container_header_size);
    std::memcpy(at, "LOBJ", 4);
    put16(at + 4, base_header_size);
    put16(at + 6, 1);
    put32(at + 8, static_cast<std::uint32_t>(size));
    put32(at + 12, log_container);
    put16(at + 16, 2);  // zlib deflate
    put32(at + 24, static_cast<std::uint32_t>(objects_.size()));
    std::fill(compressed_.begin() + static_cast<std::ptrdiff_t>(size), compressed_.end(), std::uint8_t{0});
    uncompressed_size_ += base_header_size + container_header_size + objects_.size();
    objects_.clear();
    output_.write(reinterpret_cast<const char*>(compressed_.data()), static_cast<std::streamsize>(compressed_.size()));
    check();
  }

  void start(std::int64_t start) {
    started_ = true;
    start_ = start;
    uncompressed_size_ = file_header_size;
    write_header();
  }

  static void put_date(std::uint8_t* at, std::int64_t time) {
    const CivilTime civil = civil_from_nanoseconds(time);
    std::int64_t days = time / (86'400LL * 1'000'000'000LL);
    if (time % (86'400LL * 1'000'000'000LL) < 0) --days;
    put16(at, static_cast<std::uint32_t>(civil.year));
    put16(at + 2, civil.month);
    put16(at + 4, weekday_of(days));
    put16(at + 6, civil.day);
    put16(at + 8, civil.hour);
    put16(at + 10, civil.minute);
    put16(at + 12, civil.second);
    put16(at + 14, civil.millisecond);
  }

  void write_header() {
    std::array<std::uint8_t, file_header_size> header{};
    std::memcpy(header.data(), "LOGG", 4);
    put32(header.data() + 4, file_header_size);
    header[8] = 0;  // application: none of Vector's
    header[9] = 0;  // application version 0.1.0 (hilemu's)
    header[10] = 1;
    header[11] = 0;
    header[12] = 4;  // binary log format version 4.7.1.0 (as CANoe 10 writes)
    header[13] = 7;
    header[14] = 1;
    header[15] = 0;
    put64(header.data() + 16, file_size_);
    put64(header.data() + 24, uncompressed_size_);
    put32(header.data() + 32, static_cast<std::uint32_t>(std::min<std::uint64_t>(object_count_, 0xFFFFFFFFU)));
    put_date(header.data() + 40, start_);
    put_date(header.data() + 56, latest_.value_or(start_));
    output_.write(reinterpret_cast<const char*>(header.data()), static_cast<std::streamsize>(header.size()));
    check();
  }

  void check() const {
    if (!output_) throw output_error("cannot write (disk full, or the file or pipe was closed?)");
  }

  std::ostream& output_;
  std::vector<std::uint8_t> objects_;     // the container being filled, uncompressed
  std::vector<std::uint8_t> compressed_;  // the container as written
  VectorChannelNumbers numbers_{max_channel_number};
  std::int64_t start_ = 0;
  std::int64_t last_ = 0;                 // the time of the entry before
  std::optional<std::int64_t> earliest_;  // before the first container is written
  std::optional<std::int64_t> latest_;
  bool times_may_go_back_ = false;  // declared (APP_TEXT) before the first entry earlier than the one before
  bool socketcan_errors_ = false;   // declared (APP_TEXT) before the first error frame
  std::uint64_t object_count_ = 0;
  std::uint64_t uncompressed_size_ = 0;
  std::uint64_t file_size_ = 0;
  bool started_ = false;
  bool closed_ = false;
  bool direction_unknown_ = false;
};

FrameLogMatch sniff_blf(std::string_view head) {
  return head.starts_with("LOGG") ? FrameLogMatch::certain : FrameLogMatch::no;
}

}  // namespace

const FrameLogFormat& blf_frame_log_format() {
  static constexpr std::array<std::string_view, 1> extensions = {".blf"};
  static const FrameLogFormat format = make_frame_log_format<BlfLogReader, BlfLogWriter>(
      "blf", "Vector BLF binary log (CANoe, CANalyzer): zlib containers, classic, CAN FD and error frames", extensions,
      sniff_blf);
  return format;
}

}  // namespace hilemu::can
