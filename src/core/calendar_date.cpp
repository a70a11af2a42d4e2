#include "hddcal/core/calendar_date.hpp"

#include <fmt/format.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <optional>

#include "hddcal/core/errors.hpp"

namespace hddcal {

namespace {

std::chrono::year_month_day ymd_of(const CalendarDate& d) {
  return {std::chrono::year(d.year), std::chrono::month(static_cast<unsigned>(d.month)),
          std::chrono::day(static_cast<unsigned>(d.day))};
}

}  // namespace

CalendarDate calendar_date(int year, int month, int day) {
  const CalendarDate d{year, month, day};
  if (year < 1 || year > 9999 || month < 1 || month > 12 || day < 1 || day > 31 || !ymd_of(d).ok())
    throw ArgumentError(fmt::format("{:04d}-{:02d}-{:02d} is not a date", year, month, day));
  return d;
}

CalendarDate parse_iso_date(std::string_view text) {
  const auto fail = [&] {
    const std::string shown(text.substr(0, 40));
    return ArgumentError(fmt::format("'{}{}' is not a date YYYY-MM-DD", shown, text.size() > 40 ? "…" : ""));
  };
  if (text.size() != 10 || text[4] != '-' || text[7] != '-') throw fail();
  int v[3] = {0, 0, 0};
  const std::size_t at[3] = {0, 5, 8}, len[3] = {4, 2, 2};
  for (int i = 0; i < 3; ++i) {
    const char* b = text.data() + at[i];
    for (std::size_t c = 0; c < len[i]; ++c)
      if (b[c] < '0' || b[c] > '9') throw fail();
    std::from_chars(b, b + len[i], v[i]);
  }
  try {
    return calendar_date(v[0], v[1], v[2]);
  } catch (const ArgumentError&) {
    throw fail();
  }
}

double epoch_seconds(const CalendarDate& date) {
  return static_cast<double>(std::chrono::sys_days(ymd_of(date)).time_since_epoch().count()) * 86400.0;
}

namespace {

/// The digits of `text` at [at, at + n) as a number; nullopt where one is not a digit.
std::optional<int> digits(std::string_view text, std::size_t at, std::size_t n) {
  if (text.size() < at + n) return std::nullopt;
  int v = 0;
  for (std::size_t c = at; c < at + n; ++c) {
    if (text[c] < '0' || text[c] > '9') return std::nullopt;
    v = v * 10 + (text[c] - '0');
  }
  return v;
}

}  // namespace

double parse_iso_utc(std::string_view text) {
  const auto fail = [&](const char* why) {
    const std::string shown(text.substr(0, 40));
    return ArgumentError(fmt::format("'{}{}' is not a time in UTC (YYYY-MM-DDTHH:MM:SSZ): {}", shown,
                                     text.size() > 40 ? "…" : "", why));
  };
  if (text.size() < 20 || (text[10] != 'T' && text[10] != 't' && text[10] != ' ') || text[13] != ':' || text[16] != ':')
    throw fail("not of that shape");
  CalendarDate date;
  try {
    date = parse_iso_date(text.substr(0, 10));
  } catch (const ArgumentError&) {
    throw fail("no such date");
  }
  const auto h = digits(text, 11, 2), mi = digits(text, 14, 2), s = digits(text, 17, 2);
  if (!h || !mi || !s) throw fail("not of that shape");
  if (*h > 23 || *mi > 59 || *s > 60) throw fail("an hour, minute or second out of range");
  std::size_t i = 19;
  double fraction = 0.0;
  if (i < text.size() && text[i] == '.') {
    double scale = 0.1;
    for (++i; i < text.size() && text[i] >= '0' && text[i] <= '9'; ++i, scale /= 10) fraction += (text[i] - '0') * scale;
    if (text[i - 1] == '.') throw fail("no digits after the decimal point");
  }
  const std::string_view zone = text.substr(i);
  if (zone != "Z" && zone != "z" && zone != "+00:00" && zone != "-00:00" && zone != "+0000")
    throw fail("not in UTC (Z or +00:00)");
  return epoch_seconds(date) + *h * 3600.0 + *mi * 60.0 + *s + fraction;
}

std::string format_iso_utc(double seconds) {
  const double ms = std::round(seconds * 1000.0);
  const auto day = static_cast<long long>(std::floor(ms / 86'400'000.0));
  const auto in_day = static_cast<long long>(ms - static_cast<double>(day) * 86'400'000.0);
  const std::chrono::year_month_day ymd{std::chrono::sys_days{std::chrono::days{day}}};
  return fmt::format("{:04d}-{:02d}-{:02d}T{:02d}:{:02d}:{:02d}.{:03d}Z", static_cast<int>(ymd.year()),
                     static_cast<unsigned>(ymd.month()), static_cast<unsigned>(ymd.day()), in_day / 3'600'000,
                     in_day / 60'000 % 60, in_day / 1000 % 60, in_day % 1000);
}

double CalendarDate::decimal_year() const {
  using namespace std::chrono;
  const sys_days day0{std::chrono::year(year) / January / 1};
  const sys_days next{std::chrono::year(year + 1) / January / 1};
  const double in_year = static_cast<double>((next - day0).count());
  return year + static_cast<double>((sys_days(ymd_of(*this)) - day0).count()) / in_year;
}

std::string CalendarDate::to_string() const { return fmt::format("{:04d}-{:02d}-{:02d}", year, month, day); }

}  // namespace hddcal
