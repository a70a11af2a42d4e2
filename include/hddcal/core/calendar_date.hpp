// A calendar date as the formats write it (ISO 8601, YYYY-MM-DD), and its decimal year: the one
// parser of dates for every reader, option and binding (the survey's date for the World Magnetic
// Model, a calibration's date).
#pragma once

#include <string>
#include <string_view>

namespace hddcal {

/// A day of the proleptic Gregorian calendar, years 1–9999.
struct CalendarDate {
  int year = 2025, month = 1, day = 1;
  /// The date's decimal year: year + (day of the year − 1) / (days in the year), as the World
  /// Magnetic Model counts time (2025-01-01 is 2025.0, 2025-07-02 is 2025.5).
  double decimal_year() const;
  std::string to_string() const;  ///< YYYY-MM-DD
};

/// `text` as YYYY-MM-DD (exactly ten characters, a day that exists: 2025-02-29 does not).
/// Throws ArgumentError naming the text otherwise.
CalendarDate parse_iso_date(std::string_view text);

/// The date of year, month and day; throws ArgumentError for a day that does not exist.
CalendarDate calendar_date(int year, int month, int day);

/// Seconds since 1970-01-01T00:00:00Z of the day's start (UTC).
double epoch_seconds(const CalendarDate& date);

/// A time in UTC as the formats write it (ISO 8601): `YYYY-MM-DDTHH:MM:SS[.fff]` followed by `Z`
/// or `+00:00` (a space may stand for the T), read as seconds since 1970-01-01T00:00:00Z (leap
/// seconds not counted, as POSIX and IAGA-2002 count). Another offset than UTC's, an hour beyond
/// 23, a minute or second beyond 59 (60.x, a leap second, is read as 59.x + 1) or a day that
/// does not exist throws ArgumentError naming the text.
double parse_iso_utc(std::string_view text);
/// `seconds` since 1970 as `YYYY-MM-DDTHH:MM:SS.sssZ` (milliseconds).
std::string format_iso_utc(double seconds);

}  // namespace hddcal
