#include "hddcal/core/calendar_date.hpp"

#include <fmt/format.h>

#include <charconv>
#include <chrono>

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

double CalendarDate::decimal_year() const {
  using namespace std::chrono;
  const sys_days day0{std::chrono::year(year) / January / 1};
  const sys_days next{std::chrono::year(year + 1) / January / 1};
  const double in_year = static_cast<double>((next - day0).count());
  return year + static_cast<double>((sys_days(ymd_of(*this)) - day0).count()) / in_year;
}

std::string CalendarDate::to_string() const { return fmt::format("{:04d}-{:02d}-{:02d}", year, month, day); }

}  // namespace hddcal
