// INTERMAGNET's IAGA-2002 format: a base station's record.
#include "hddcal/io/iaga2002.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "hddcal/core/calendar_date.hpp"
#include "hddcal/core/errors.hpp"
#include "io/csv.hpp"

namespace hddcal {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kArcMinute = std::numbers::pi / (180.0 * 60.0);
/// A day file of second data has 86,400 rows; a month of them 2.7 M (~190 MB).
constexpr std::uintmax_t kMaxIaga2002Bytes = std::uintmax_t{256} << 20;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '|' || s.back() == '\r')) s.remove_suffix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  return s;
}

std::vector<std::pair<std::string_view, std::size_t>> words(std::string_view line) {
  std::vector<std::pair<std::string_view, std::size_t>> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t b = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > b && line.substr(b, i - b) != "|") out.emplace_back(line.substr(b, i - b), b + 1);
  }
  return out;
}

/// "2014-11-01" "00:01:00.000" as seconds since 1970 (UTC, core/calendar_date's parser); unset
/// when not one.
std::optional<double> epoch_seconds(std::string_view date, std::string_view time) {
  try {
    return parse_iso_utc(fmt::format("{}T{}Z", date, time));
  } catch (const ArgumentError&) {
    return std::nullopt;
  }
}

struct Header {
  std::string elements;  ///< the data columns' last letters, in order ("HDZF")
  std::size_t line = 0;
};

void header_record(std::string_view line, std::size_t no, BaseStationRecord& r, const std::string& source) {
  if (line.size() < 25) return;
  const std::string label = csv::lower(trim(line.substr(0, 24)));
  const std::string_view value = trim(line.substr(24));
  const auto number = [&](const char* what) {
    return csv::parse_number(trim(value.substr(0, value.find(' '))), source, no, 25, what);
  };
  if (label == "station name") r.station = std::string(value);
  else if (label == "iaga code") r.code = std::string(value);
  else if (label == "geodetic latitude") r.latitude_deg = number("the latitude");
  else if (label == "geodetic longitude") r.longitude_deg = std::remainder(number("the longitude"), 360.0);
  else if (label == "elevation") r.elevation_m = number("the elevation");
  else if (label == "reported") r.reported = std::string(value);
  else if (label == "data type") r.data_type = csv::lower(value);
  else if (label.starts_with("# decbas")) {
    r.baseline_declination_rad = number("DECBAS") / 10.0 * kArcMinute;
  }
}

/// The column header's elements ("BOUH BOUD BOUZ BOUF" → "HDZF"), refused where hddcal cannot
/// turn them to north, east, down.
Header column_header(std::string_view line, std::size_t no, const BaseStationRecord& r, const std::string& source) {
  const auto w = words(line);
  if (w.size() < 4 || csv::lower(w[0].first) != "date" || csv::lower(w[1].first) != "time" || csv::lower(w[2].first) != "doy")
    throw InputError(source, no, 1, "expected the column header DATE TIME DOY and the elements");
  Header h{"", no};
  for (std::size_t i = 3; i < w.size(); ++i) {
    const char e = static_cast<char>(std::toupper(static_cast<unsigned char>(w[i].first.back())));
    if (e == 'U' || e == 'V' || e == 'W')
      throw InputError(source, no, w[i].second,
                       fmt::format("element {}: the UVW orientation is not taken (HDZF, HEZF, XYZF, DHZF or F alone)",
                                   csv::excerpt(w[i].first)));
    if (std::string("HDEXYZFGS").find(e) == std::string::npos)
      throw InputError(source, no, w[i].second, fmt::format("unknown element {} (H, D, E, X, Y, Z, F)", csv::excerpt(w[i].first)));
    h.elements += e;
  }
  const auto has = [&](char c) { return h.elements.find(c) != std::string::npos; };
  const bool horizontal = (has('H') && (has('D') || has('E'))) || (has('X') && has('Y'));
  if (!horizontal && !has('F'))
    throw InputError(source, no, 1, fmt::format("elements {}: neither a horizontal vector (H with D or E, X with Y) nor F",
                                                h.elements));
  (void)r;
  return h;
}

/// One data row's field in the file's own frame turned to true north, east, down.
void data_row(std::string_view line, std::size_t no, const Header& h, BaseStationRecord& r, const std::string& source) {
  const auto w = words(line);
  if (w.size() != 3 + h.elements.size())
    throw InputError(source, no, 1, fmt::format("expected {} fields (DATE TIME DOY {}), found {}", 3 + h.elements.size(),
                                                h.elements, w.size()));
  const auto t = epoch_seconds(w[0].first, w[1].first);
  if (!t) throw InputError(source, no, 1, fmt::format("'{} {}' is not a date and time", csv::excerpt(w[0].first), csv::excerpt(w[1].first)));
  if (!r.time_s.empty()) {
    const double step = *t - r.time_s.back();
    if (!(step > 0)) throw InputError(source, no, 1, "the time does not increase");
    if (r.interval_s == 0) r.interval_s = step;
    if (step > 5.5 * r.interval_s)
      throw InputError(source, no, 1, fmt::format("a gap of {:g} s after the sample before (the interval {:g} s)", step, r.interval_s));
  }
  double v[128];
  std::fill(v, v + 128, kNaN);
  for (std::size_t i = 0; i < h.elements.size(); ++i) {
    const double x = csv::parse_number(w[3 + i].first, source, no, w[3 + i].second, "a value");
    v[static_cast<unsigned char>(h.elements[i])] = (std::abs(x - 99999.0) < 0.5 || std::abs(x - 88888.0) < 0.5) ? kNaN : x;
  }
  const auto at = [&](char c) { return v[static_cast<unsigned char>(c)]; };
  double along = kNaN, across = kNaN;
  if (h.elements.find('X') != std::string::npos) {
    along = at('X'), across = at('Y');
  } else if (h.elements.find('H') != std::string::npos) {
    along = at('H');
    across = h.elements.find('E') != std::string::npos ? at('E') : at('H') * std::sin(at('D') * kArcMinute);
    if (h.elements.find('D') != std::string::npos) along = at('H') * std::cos(at('D') * kArcMinute);
  }
  const double b = r.baseline_declination_rad.value_or(0.0);
  const bool variation = r.data_type.empty() || r.data_type == "variation";
  const double turn = variation ? b : 0.0;  // definitive D is the declination itself
  r.field_NED_nT.emplace_back(along * std::cos(turn) - across * std::sin(turn), along * std::sin(turn) + across * std::cos(turn),
                              at('Z'));
  r.total_nT.push_back(at('F'));
  r.time_s.push_back(*t);
}

}  // namespace

BaseStationRecord parse_iaga2002(std::string_view text, const std::string& source) {
  BaseStationRecord r;
  r.source = source;
  std::optional<Header> header;
  std::size_t no = 0, pos = 0;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    std::string_view line = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    for (std::size_t c = 0; c < line.size(); ++c)
      if (const auto ch = static_cast<unsigned char>(line[c]); (ch < 0x20 && ch != '\t') || ch == 0x7F)
        throw InputError(source, no, c + 1, fmt::format("not an IAGA-2002 text file: control byte 0x{:02X}", ch));
    if (trim(line).empty()) continue;
    if (!header) {
      if (csv::lower(trim(line)).starts_with("date")) header = column_header(line, no, r, source);
      else header_record(line, no, r, source);
      continue;
    }
    data_row(line, no, *header, r, source);
  }
  if (!header) throw InputError(source, no, 1, "no column header (DATE TIME DOY ...): not an IAGA-2002 file");
  if (r.time_s.empty()) throw InputError(source, header->line, 1, "no data row");
  if (r.interval_s == 0) r.interval_s = 60.0;
  if (r.reported.empty()) r.reported = header->elements;
  return r;
}

BaseStationRecord read_iaga2002(const std::filesystem::path& path) {
  return parse_iaga2002(csv::read_text(path, kMaxIaga2002Bytes), path.string());
}

BaseStationRecord read_iaga2002_files(const std::vector<std::filesystem::path>& paths) {
  if (paths.empty()) throw ArgumentError("a base station: at least one IAGA-2002 file");
  BaseStationRecord all = read_iaga2002(paths.front());
  for (std::size_t i = 1; i < paths.size(); ++i) {
    const BaseStationRecord r = read_iaga2002(paths[i]);
    if (r.code != all.code || r.reported != all.reported)
      throw InputError(paths[i].string(), 0, 0,
                       fmt::format("station {} ({}), where {} is {} ({})", r.code, r.reported, paths.front().string(),
                                   all.code, all.reported));
    if (!(r.time_s.front() > all.time_s.back()))
      throw InputError(paths[i].string(), 0, 0, "begins before the file before it ends: give the files in time order");
    if (r.time_s.front() - all.time_s.back() > 5.5 * all.interval_s)
      throw InputError(paths[i].string(), 0, 0,
                       fmt::format("a gap of {:g} s after the file before it", r.time_s.front() - all.time_s.back()));
    all.time_s.insert(all.time_s.end(), r.time_s.begin(), r.time_s.end());
    all.field_NED_nT.insert(all.field_NED_nT.end(), r.field_NED_nT.begin(), r.field_NED_nT.end());
    all.total_nT.insert(all.total_nT.end(), r.total_nT.begin(), r.total_nT.end());
    all.source += ", " + paths[i].string();
  }
  return all;
}

std::string iaga2002_text(const BaseStationRecord& r) {
  if (r.time_s.empty() || r.field_NED_nT.size() != r.time_s.size() || r.total_nT.size() != r.time_s.size())
    throw ArgumentError("iaga2002_text: a record of samples, each with its vector and F");
  const auto header = [](std::string_view label, const std::string& value) {
    return fmt::format(" {:<22} {:<45}|\n", label, value);
  };
  const std::string code = r.code.empty() ? std::string("SYN") : r.code;
  std::string out = header("Format", "IAGA-2002") + header("Source of Data", "hddcal") +
                    header("Station Name", r.station.empty() ? code : r.station) + header("IAGA CODE", code) +
                    header("Geodetic Latitude", fmt::format("{:.3f}", r.latitude_deg)) +
                    header("Geodetic Longitude", fmt::format("{:.3f}", r.longitude_deg < 0 ? r.longitude_deg + 360.0 : r.longitude_deg)) +
                    header("Elevation", fmt::format("{:.0f}", r.elevation_m)) + header("Reported", "XYZF") +
                    header("Data Interval Type", fmt::format("{:g}-second", r.interval_s > 0 ? r.interval_s : 60.0)) +
                    header("Data Type", r.data_type.empty() ? std::string("variation") : r.data_type);
  out += fmt::format("DATE       TIME         DOY     {0}X      {0}Y      {0}Z      {0}F   |\n", code.substr(0, 3));
  const auto value = [](double v) { return std::isfinite(v) ? fmt::format("{:9.2f}", v) : std::string(" 99999.00"); };
  for (std::size_t i = 0; i < r.time_s.size(); ++i) {
    if (i > 0 && !(r.time_s[i] > r.time_s[i - 1])) throw ArgumentError("iaga2002_text: the times must increase");
    const std::string iso = format_iso_utc(r.time_s[i]);  // YYYY-MM-DDTHH:MM:SS.sssZ
    const int year = std::stoi(iso.substr(0, 4));
    const int doy = static_cast<int>(std::floor((r.time_s[i] - epoch_seconds(calendar_date(year, 1, 1))) / 86400.0)) + 1;
    const Eigen::Vector3d& b = r.field_NED_nT[i];
    out += fmt::format("{} {} {:03d}   {} {} {} {}\n", iso.substr(0, 10), iso.substr(11, 12), doy, value(b.x()), value(b.y()),
                       value(b.z()), value(r.total_nT[i]));
  }
  return out;
}

}  // namespace hddcal
