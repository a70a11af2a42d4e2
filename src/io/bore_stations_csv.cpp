// Survey stations as the bore path reads them (md, inclination, azimuth) and the tie-on.
#include "hddcal/io/bore_stations_csv.hpp"

#include <fmt/format.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "io/csv.hpp"

namespace hddcal {

namespace {

/// A well has at most tens of thousands of stations (16 MiB is ~500,000 ISCWSA rows, whose
/// per-source covariances take ~1.3 GB).
constexpr std::uintmax_t kMaxStationsBytes = std::uintmax_t{16} << 20;
/// The largest measured depth taken (m): ten times the longest well drilled.
constexpr double kMaxDepthM = 100e3;
/// A TVD beyond 20 km above or below the reference is no bore's (m).
constexpr double kMaxTvdM = 20e3;
/// A course may not turn by more than this (rad): at 180° its arc is undefined.
constexpr double kMaxDoglegRad = kPi - 1e-6;

/// The course from `p` to `s`: refused (at the inclination's cell) when it turns the bore round
/// (its arc undefined) or bends beyond kMaxDoglegPer30mRad.
void check_course(const BoreStation& p, const BoreStation& s, const std::string& source, std::size_t line,
                  std::size_t column) {
  const double dogleg = course_dogleg_rad(p, s);
  if (dogleg > kMaxDoglegRad)
    throw InputError(source, line, column, "the course turns the bore round (a 180° dogleg): its arc is undefined");
  const double course_m = s.md_m - p.md_m;
  if (course_beyond_dogleg_limit(p, s))
    throw InputError(source, line, column,
                     fmt::format("the course from md {} bends {:.1f}° in {:.3g} m ({:.0f}°/30 m): no drill string "
                                 "bends beyond {:.0f}°/30 m; a mistyped angle, or md in other units?",
                                 csv::excerpt(p.md_text), rad2deg(dogleg), course_m, rad2deg(dogleg) * 30.0 / course_m,
                                 kMaxDoglegPer30mDeg));
}

/// Stations whose every inclination is at most π and every azimuth at most 2π, some inclination
/// beyond 0.5 (28° in radians, a bore that leaves the vertical) and some course of 30 m: in
/// degrees that is a hole within 3° of the vertical heading only north (0–6.3°), in radians any
/// bore. Refused with the likely cause.
void check_not_radians(const std::vector<BoreStation>& st, const std::string& source, std::size_t line,
                       std::size_t column) {
  double max_inc = 0, max_az = 0;
  for (const auto& s : st) max_inc = std::max(max_inc, s.inclination_rad), max_az = std::max(max_az, s.azimuth_rad);
  // the values as written (deg) are 180/π times the radians read
  const double inc_written = rad2deg(max_inc), az_written = rad2deg(max_az);
  if (inc_written <= kPi && az_written <= 2 * kPi && inc_written > 0.5 && st.back().md_m - st.front().md_m >= 30.0)
    throw InputError(source, line, column,
                     fmt::format("every inclination is at most π ({:.3g}) and every azimuth at most 2π ({:.3g}): the "
                                 "angles look like radians; degrees expected",
                                 inc_written, az_written));
}
/// A survey result's inclination_deg and 90° + pitch_deg agree to its printed digits (deg).
constexpr double kInclinationPitchTolDeg = 0.01;
constexpr std::size_t kNoColumn = static_cast<std::size_t>(-1);

/// Row `r`'s md (× `to_m`), inclination and azimuth as written (rad, the azimuth not yet turned
/// to true), checked at their cells; a survey result's inclination against its pitch (column
/// `c_pitch`, kNoColumn for none).
BoreStation station_of_row(const csv::Row& r, const std::string& source, std::size_t md, std::size_t inc, std::size_t az,
                           std::size_t c_pitch, double to_m) {
  BoreStation s;
  s.md_text = std::string(r.fields[md]);
  s.md_m = csv::parse_number(r.fields[md], source, r.line, r.positions[md], "measured depth") * to_m;
  const double i = csv::parse_number(r.fields[inc], source, r.line, r.positions[inc], "inclination");
  if (i < 0 || i > 180) throw InputError(source, r.line, r.positions[inc], "an inclination lies in 0…180°");
  if (c_pitch != kNoColumn) {
    const double pitch = csv::parse_number(r.fields[c_pitch], source, r.line, r.positions[c_pitch], "pitch");
    if (std::abs(i - (90.0 + pitch)) > kInclinationPitchTolDeg)
      throw InputError(source, r.line, r.positions[inc],
                       fmt::format("inclination_deg {} is not 90° + pitch_deg ({}): a survey result of the old "
                                   "convention (90° − pitch) turns the bore upside down; survey it again",
                                   csv::excerpt(r.fields[inc]), csv::excerpt(r.fields[c_pitch])));
  }
  const double a = csv::parse_number(r.fields[az], source, r.line, r.positions[az], "azimuth");
  if (a < -360 || a > 720) throw InputError(source, r.line, r.positions[az], "an azimuth lies in 0…360°");
  s.inclination_rad = deg2rad(i);
  s.azimuth_rad = deg2rad(a);
  return s;
}

}  // namespace

std::vector<BoreStation> parse_bore_stations(std::string_view text, const std::string& source,
                                             const SiteReference& reference, StationUnits* units) {
  const csv::Table t = csv::parse(text, source);
  const auto& h = t.header;
  // The ISCWSA layout (md in the reference's units, true or grid azimuth) or a survey result.
  const auto c_md = csv::find_column(h, {"md"});
  const auto c_mdm = csv::find_column(h, {"md_m"});
  const bool survey = !c_md && c_mdm;
  if (!c_md && !c_mdm) {
    if (csv::find_column(h, {"acc_x"}))
      throw InputError(source, h.line, 1,
                       "missing column 'md': these are raw readings (acc_x …); give the stations' angles: a survey "
                       "result (hddcal survey … -o STATIONS.csv) or md,inclination_deg,azimuth_true_deg");
    throw InputError(source, h.line, 1, "missing column 'md' (or 'md_m' of a survey result)");
  }
  const std::size_t md = c_md ? *c_md : *c_mdm;
  const std::size_t inc = csv::required_column(h, {"inclination_deg"}, source);
  const std::size_t az = survey ? csv::required_column(h, {"azimuth_deg"}, source) : csv::required_column(h, {"azimuth_true_deg"}, source);
  const double to_m = survey ? 1.0 : reference.depth_to_m();
  const double turn = survey ? reference.declination_rad : (reference.grid_azimuth ? reference.convergence_rad : 0.0);
  if (units) *units = StationUnits{to_m, turn, {}};
  // A survey result's inclination is 90° + pitch (formats.md); an old one's 90° − pitch.
  const std::size_t c_pitch = survey ? csv::find_column(h, {"pitch_deg"}).value_or(kNoColumn) : kNoColumn;
  // A survey result's station that failed its checks (|g|, |B|, dip against the references) is
  // not to be trusted: left out, and said (formats.md: the stations a path is made from pass).
  const std::size_t c_failed = survey ? csv::find_column(h, {"failed_checks"}).value_or(kNoColumn) : kNoColumn;
  std::vector<std::string> left_out;
  std::vector<BoreStation> out;
  out.reserve(t.rows.size());
  for (const auto& r : t.rows) {
    if (c_failed != kNoColumn && !csv::unescape(r.fields[c_failed]).empty()) {
      left_out.push_back(fmt::format("md {} ({})", csv::excerpt(r.fields[md]), csv::excerpt(csv::unescape(r.fields[c_failed]))));
      continue;
    }
    BoreStation s = station_of_row(r, source, md, inc, az, c_pitch, to_m);
    if (std::abs(s.md_m) > kMaxDepthM)
      throw InputError(source, r.line, r.positions[md], fmt::format("a measured depth beyond {} km", kMaxDepthM / 1000));
    if (!out.empty() && !(s.md_m > out.back().md_m))
      throw InputError(source, r.line, r.positions[md],
                       fmt::format("the measured depth must increase from station to station ({} after {})",
                                   csv::excerpt(s.md_text), csv::excerpt(out.back().md_text)));
    double azimuth = s.azimuth_rad + turn;
    azimuth = std::fmod(azimuth, 2 * kPi);
    if (azimuth < 0) azimuth += 2 * kPi;
    s.azimuth_rad = azimuth;
    if (!out.empty()) check_course(out.back(), s, source, r.line, r.positions[inc]);
    out.push_back(std::move(s));
  }
  if (out.size() < 2)
    throw InputError(source, h.line, 1,
                     left_out.empty() ? "a bore path needs at least two stations"
                                      : fmt::format("a bore path needs at least two stations that pass their checks ({} "
                                                    "fail: a wrong reference?)",
                                                    left_out.size()));
  check_not_radians(out, source, h.line, h.positions[inc]);
  if (units) units->left_out = std::move(left_out);
  return out;
}

std::vector<BoreStation> read_bore_stations(const std::filesystem::path& path, const SiteReference& reference,
                                            StationUnits* units) {
  return parse_bore_stations(csv::read_csv_text(path, kMaxStationsBytes), path.string(), reference, units);
}

TieOn tie_on_from(const std::vector<double>& v, const StationUnits& units, const std::string& what) {
  if (v.size() != 6) throw ArgumentError(what + ": six numbers MD,INC,AZ,NORTH,EAST,TVD expected");
  for (double x : v)
    if (!std::isfinite(x)) throw ArgumentError(what + ": every number must be finite");
  // A tie-on straight up (180°) is no bore's; 0° is the top of a vertical hole.
  if (v[1] < 0 || v[1] >= 180)
    throw ArgumentError(fmt::format("{}: the inclination {:g}° lies outside 0…180° (0 straight down, 90 level)", what, v[1]));
  if (v[2] < 0 || v[2] > 360)
    throw ArgumentError(fmt::format("{}: the azimuth {:g}° lies outside 0…360° (clockwise from north)", what, v[2]));
  if (v[0] < 0) throw ArgumentError(fmt::format("{}: the md {:g} is negative (md counts from the rig's reference)", what, v[0]));
  if (std::abs(v[0] * units.depth_to_m) > kMaxDepthM || Eigen::Vector3d(v[3], v[4], v[5]).cwiseAbs().maxCoeff() > kMaxDepthM)
    throw ArgumentError(fmt::format("{}: a depth or position beyond {} km", what, kMaxDepthM / 1000));
  if (std::abs(v[5]) > kMaxTvdM)
    throw ArgumentError(fmt::format("{}: the TVD {:g} m lies beyond {:g} km of the surface (the deepest wells reach 12 km)",
                                    what, v[5], kMaxTvdM / 1000));
  TieOn t;
  t.station.md_m = v[0] * units.depth_to_m;
  t.station.md_text = fmt::format("{:g}", v[0]);
  t.station.inclination_rad = deg2rad(v[1]);
  double azimuth = std::fmod(deg2rad(v[2]) + units.azimuth_turn_rad, 2 * kPi);
  if (azimuth < 0) azimuth += 2 * kPi;
  t.station.azimuth_rad = azimuth;
  t.position_N = Eigen::Vector3d(v[3], v[4], v[5]);
  return t;
}

}  // namespace hddcal

