#pragma once
// Calendar dates of the Vector log formats (an ASC `date` line, a BLF header's SYSTEMTIME) and the
// nanoseconds since 1970 that frames carry. The formats name no time zone; hilemu takes their dates
// as UTC, both ways, so that a log converts to the same times on every machine (python-can and
// can-utils take them as local time: run them with TZ=UTC to compare).

#include <cstdint>
#include <optional>

namespace hilemu::can {

struct CivilTime {
  std::int32_t year = 1970;
  std::uint32_t month = 1;  // 1..12
  std::uint32_t day = 1;    // 1..31
  std::uint32_t hour = 0;
  std::uint32_t minute = 0;
  std::uint32_t second = 0;
  std::uint32_t millisecond = 0;
};

// Days 1970-01-01 .. the date (negative before), by the proleptic Gregorian calendar.
std::int64_t days_from_civil(std::int32_t year, std::uint32_t month, std::uint32_t day);
// The UTC date of a time (nanoseconds since 1970, whole milliseconds kept).
CivilTime civil_from_nanoseconds(std::int64_t nanoseconds);
// Nanoseconds since 1970 of a UTC date; nullopt for a field out of its range or a time past int64.
std::optional<std::int64_t> nanoseconds_from_civil(const CivilTime& time);
// 0 = Sunday .. 6 = Saturday.
std::uint32_t weekday_of(std::int64_t days_since_1970);

}  // namespace hilemu::can
