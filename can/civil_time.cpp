#include "can/civil_time.hpp"

#include <limits>

namespace hilemu::can {

namespace {
constexpr std::int64_t nanoseconds_per_day = 86'400LL * 1'000'000'000LL;
constexpr std::int64_t nanoseconds_per_millisecond = 1'000'000;

bool leap(std::int32_t year) { return (year % 4 == 0 && year % 100 != 0) || year % 400 == 0; }

std::uint32_t days_in_month(std::int32_t year, std::uint32_t month) {
  static constexpr std::uint32_t days[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  return month == 2 && leap(year) ? 29 : days[month - 1];
}
}  // namespace

// Howard Hinnant's days_from_civil (public domain algorithm).
std::int64_t days_from_civil(std::int32_t year, std::uint32_t month, std::uint32_t day) {
  const std::int64_t y = static_cast<std::int64_t>(year) - (month <= 2 ? 1 : 0);
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const std::int64_t year_of_era = y - era * 400;
  const std::int64_t day_of_year = (153 * (month > 2 ? month - 3 : month + 9) + 2) / 5 + day - 1;
  const std::int64_t day_of_era = year_of_era * 365 + year_of_era / 4 - year_of_era / 100 + day_of_year;
  return era * 146097 + day_of_era - 719468;
}

CivilTime civil_from_nanoseconds(std::int64_t nanoseconds) {
  std::int64_t days = nanoseconds / nanoseconds_per_day;
  std::int64_t rest = nanoseconds % nanoseconds_per_day;
  if (rest < 0) {
    rest += nanoseconds_per_day;
    --days;
  }
  const std::int64_t z = days + 719468;
  const std::int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const std::int64_t day_of_era = z - era * 146097;
  const std::int64_t year_of_era = (day_of_era - day_of_era / 1460 + day_of_era / 36524 - day_of_era / 146096) / 365;
  const std::int64_t day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
  const std::int64_t month_index = (5 * day_of_year + 2) / 153;
  CivilTime time;
  time.day = static_cast<std::uint32_t>(day_of_year - (153 * month_index + 2) / 5 + 1);
  time.month = static_cast<std::uint32_t>(month_index < 10 ? month_index + 3 : month_index - 9);
  time.year = static_cast<std::int32_t>(year_of_era + era * 400 + (time.month <= 2 ? 1 : 0));
  const std::int64_t milliseconds = rest / nanoseconds_per_millisecond;
  time.millisecond = static_cast<std::uint32_t>(milliseconds % 1000);
  time.second = static_cast<std::uint32_t>(milliseconds / 1000 % 60);
  time.minute = static_cast<std::uint32_t>(milliseconds / 60'000 % 60);
  time.hour = static_cast<std::uint32_t>(milliseconds / 3'600'000);
  return time;
}

std::optional<std::int64_t> nanoseconds_from_civil(const CivilTime& time) {
  if (time.year < 1 || time.year > 9999 || time.month < 1 || time.month > 12 || time.day < 1 ||
      time.day > days_in_month(time.year, time.month) || time.hour > 23 || time.minute > 59 || time.second > 60 ||
      time.millisecond > 999) {
    return std::nullopt;
  }
  const std::int64_t days = days_from_civil(time.year, time.month, time.day);
  const std::int64_t limit = std::numeric_limits<std::int64_t>::max() / nanoseconds_per_day - 1;
  if (days > limit || days < -limit) return std::nullopt;
  const std::int64_t milliseconds =
      ((static_cast<std::int64_t>(time.hour) * 60 + time.minute) * 60 + time.second) * 1000 + time.millisecond;
  return days * nanoseconds_per_day + milliseconds * nanoseconds_per_millisecond;
}

std::uint32_t weekday_of(std::int64_t days_since_1970) {
  const std::int64_t weekday = (days_since_1970 + 4) % 7;  // 1970-01-01 was a Thursday
  return static_cast<std::uint32_t>(weekday < 0 ? weekday + 7 : weekday);
}

}  // namespace hilemu::can
