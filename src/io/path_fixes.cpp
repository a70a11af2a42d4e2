#include "hddcal/io/path_fixes.hpp"
#include "hddcal/io/bore_stations_csv.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <array>
#include <map>
#include <functional>
#include <cmath>

#include "hddcal/core/errors.hpp"
#include "hddcal/io/csv_field.hpp"
#include "io/csv.hpp"

namespace hddcal {

namespace {

constexpr std::uintmax_t kMaxFixesBytes = std::uintmax_t{16} << 20;
constexpr double kMaxPositionM = 100e3;  ///< a position or md beyond 100 km is no bore's
constexpr double kMaxSigmaM = 1e3;       ///< a fix with σ beyond 1 km says nothing

}  // namespace

namespace {

/// The columns of a fix relative to the unit: its vector and covariance (`track`'s layout).
struct RelativeColumns {
  std::array<std::size_t, 3> rel, sigma, cov;
  explicit RelativeColumns(const csv::Header& h, const std::string& source) {
    const auto col = [&](const char* name) { return csv::required_column(h, {name}, source); };
    rel = {col("rel_north_m"), col("rel_east_m"), col("rel_down_m")};
    sigma = {col("sigma_north_m"), col("sigma_east_m"), col("sigma_down_m")};
    cov = {col("cov_ne_m2"), col("cov_nd_m2"), col("cov_ed_m2")};
  }
};

/// A number of row `r`'s column `c` within ±100 km (m), named `what` in the error.
double position_cell(const csv::Row& r, std::size_t c, const std::string& source, const char* what) {
  const double v = csv::parse_number(r.fields[c], source, r.line, r.positions[c], what);
  if (std::abs(v) > kMaxPositionM)
    throw InputError(source, r.line, r.positions[c], fmt::format("{} {:g} m lies beyond 100 km", what, v));
  return v;
}

/// Row `r`'s relative vector and covariance: every σ in (0, 1000) m, within a tracker's
/// reach, the covariance positive definite; InputError at the cell.
void read_relative(const csv::Row& r, const RelativeColumns& c, const std::string& source, Eigen::Vector3d& rel,
                   Eigen::Matrix3d& cov) {
  const auto num = [&](std::size_t k, const char* what) {
    return csv::parse_number(r.fields[k], source, r.line, r.positions[k], what);
  };
  cov.setZero();
  for (std::size_t a = 0; a < 3; ++a) {
    rel[static_cast<Eigen::Index>(a)] = position_cell(r, c.rel[a], source, "the relative position");
    const double s = num(c.sigma[a], "a σ");
    if (!(s > 0 && s < kMaxSigmaM))
      throw InputError(source, r.line, r.positions[c.sigma[a]], fmt::format("a σ lies in (0, 1000) m, not {:g}", s));
    cov(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(a)) = s * s;
  }
  if (rel.norm() > kMaxTrackingRangeM)
    throw InputError(source, r.line, r.positions[c.rel[0]],
                     fmt::format("the coil {:.4g} m from the unit lies beyond a tracker's reach ({:g} m): "
                                 "lengths in mm or ft instead of m?",
                                 rel.norm(), kMaxTrackingRangeM));
  const std::array<std::pair<int, int>, 3> off{{{0, 1}, {0, 2}, {1, 2}}};
  for (std::size_t i = 0; i < 3; ++i) {
    const auto [x, y] = off[i];
    cov(x, y) = cov(y, x) = num(c.cov[i], "a covariance");
  }
  if (Eigen::LLT<Eigen::Matrix3d>(cov).info() != Eigen::Success)
    throw InputError(source, r.line, r.positions[c.cov[0]],
                     "the relative position's covariance is not positive definite (|cov| ≥ the σ's product)");
}

/// The relative vector's cells: the vector to the µm, σ and covariances as the shortest text
/// that reads back as the same double.
std::string relative_cells(const Eigen::Vector3d& v, const Eigen::Matrix3d& C) {
  return fmt::format("{:.6f},{:.6f},{:.6f},{},{},{},{},{},{}", v[0], v[1], v[2], std::sqrt(C(0, 0)), std::sqrt(C(1, 1)),
                     std::sqrt(C(2, 2)), C(0, 1), C(0, 2), C(1, 2));
}

}  // namespace

/// Refuses a row that repeats an earlier one (the same md and the same measured vector, to
/// the written precision): one measurement listed twice would be trusted twice (its σ halved
/// as √2 independent fixes). `key(i)` is row i's md and vector.
template <class Key>
void refuse_repeats(const csv::Table& t, const std::string& source, const std::vector<Key>& keys) {
  std::map<Key, std::size_t> first;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const auto [it, fresh] = first.emplace(keys[i], i);
    if (!fresh)
      throw InputError(source, t.rows[i].line, 1,
                       fmt::format("the same fix as line {} (the same md and relative position): one measurement counted "
                                   "twice would be trusted twice",
                                   t.rows[it->second].line));
  }
}

std::vector<PathFix> parse_path_fixes(std::string_view text, const std::string& source, const StationUnits& units) {
  const csv::Table t = csv::parse(text, source);
  const auto& h = t.header;
  const auto col = [&](const char* name) { return csv::required_column(h, {name}, source); };
  const std::size_t md = col("md");
  const std::array<std::size_t, 3> coil{col("coil_north_m"), col("coil_east_m"), col("coil_tvd_m")};
  const RelativeColumns relative(h, source);
  const auto coil_sigma = csv::find_column(h, {"coil_sigma_m"});
  std::vector<PathFix> out;
  for (const auto& r : t.rows) {
    PathFix f;
    f.source = source;
    f.line = static_cast<int>(r.line);
    f.md_column = static_cast<int>(r.positions[md]);
    f.md_text = std::string(r.fields[md]);
    f.md_m = position_cell(r, md, source, "the measured depth") * units.depth_to_m;
    for (std::size_t a = 0; a < 3; ++a) f.coil_N[static_cast<Eigen::Index>(a)] = position_cell(r, coil[a], source, "the coil's position");
    read_relative(r, relative, source, f.rel_N, f.rel_covariance_N);
    if (coil_sigma) {
      f.coil_sigma_m = csv::parse_number(r.fields[*coil_sigma], source, r.line, r.positions[*coil_sigma], "the coil's σ");
      if (!(f.coil_sigma_m >= 0 && f.coil_sigma_m < kMaxSigmaM))
        throw InputError(source, r.line, r.positions[*coil_sigma],
                         fmt::format("the coil's σ lies in [0, 1000) m, not {:g}", f.coil_sigma_m));
    }
    out.push_back(std::move(f));
  }
  if (out.empty()) throw InputError(source, h.line, 1, "no fix: at least one row");
  std::vector<std::array<double, 4>> keys;
  for (const auto& f : out) keys.push_back({f.md_m, f.rel_N.x(), f.rel_N.y(), f.rel_N.z()});
  refuse_repeats(t, source, keys);
  return out;
}

std::vector<RangingFix> parse_ranging_fixes(std::string_view text, const std::string& source, const StationUnits& units_a,
                                            const StationUnits& units_b) {
  const csv::Table t = csv::parse(text, source);
  const auto& h = t.header;
  // Each md names its unit (md_a_m, md_a_ft) or is in its bore's stations' units (md_a).
  const auto md_column = [&](const std::string& name, double stations_to_m) {
    for (const auto& [suffix, to_m] : {std::pair<const char*, double>{"_m", 1.0}, {"_ft", 0.3048}, {"", stations_to_m}})
      if (const auto c = csv::find_column(h, {(name + suffix).c_str()})) return std::make_pair(*c, to_m);
    throw InputError(source, h.line, 1,
                     fmt::format("missing column '{0}_m' (or '{0}_ft', or '{0}' in the stations' units)", name));
  };
  const auto [md_a, a_to_m] = md_column("md_a", units_a.depth_to_m);
  const auto [md_b, b_to_m] = md_column("md_b", units_b.depth_to_m);
  const RelativeColumns relative(h, source);
  const auto attitude = csv::find_column(h, {"attitude"});
  std::vector<RangingFix> out;
  for (const auto& r : t.rows) {
    RangingFix f;
    if (attitude) {
      const std::string a = csv::lower(r.fields[*attitude]);
      if (a == "epoch") f.attitude = RangingFix::Attitude::Epoch;
      else if (a != "station" && !a.empty())
        throw InputError(source, r.line, r.positions[*attitude],
                         fmt::format("attitude '{}': station (the survey station's) or epoch (the unit's own at the "
                                     "ranging epoch, as track --ranging-out writes)",
                                     csv::excerpt(r.fields[*attitude])));
    }
    f.source = source;
    f.line = static_cast<int>(r.line);
    f.md_a_text = std::string(r.fields[md_a]);
    f.md_a = position_cell(r, md_a, source, "A's measured depth") * a_to_m;
    f.md_b = position_cell(r, md_b, source, "B's measured depth") * b_to_m;
    if (f.md_a < 0 || f.md_b < 0) throw InputError(source, r.line, r.positions[f.md_a < 0 ? md_a : md_b], "an md below 0");
    read_relative(r, relative, source, f.rel_N, f.rel_covariance_N);
    out.push_back(std::move(f));
  }
  if (out.empty()) throw InputError(source, h.line, 1, "no ranging fix: at least one row");
  std::vector<std::array<double, 5>> keys;
  for (const auto& f : out) keys.push_back({f.md_a, f.md_b, f.rel_N.x(), f.rel_N.y(), f.rel_N.z()});
  refuse_repeats(t, source, keys);
  return out;
}

std::vector<RangingFix> read_ranging_fixes(const std::filesystem::path& path, const StationUnits& units_a,
                                           const StationUnits& units_b) {
  return parse_ranging_fixes(csv::read_csv_text(path, kMaxFixesBytes), path.string(), units_a, units_b);
}

std::string ranging_fixes_to_csv(const std::vector<RangingFix>& fixes) {
  // Both md in metres, named so: the file reads the same beside stations in m or in ft.
  std::string csv = "md_a_m,md_b_m,rel_north_m,rel_east_m,rel_down_m,sigma_north_m,sigma_east_m,sigma_down_m,cov_ne_m2,"
                    "cov_nd_m2,cov_ed_m2,attitude\n";
  for (const auto& f : fixes)
    csv += fmt::format("{},{},{},{}\n", f.md_a, f.md_b, relative_cells(f.rel_N, f.rel_covariance_N),
                       f.attitude == RangingFix::Attitude::Epoch ? "epoch" : "station");
  return csv;
}

namespace {

/// FIXES.csv's rows, each followed by `extra(i)` (its further cells, with their commas).
std::string fixes_csv(const std::vector<PathFix>& fixes, std::string_view extra_header,
                      const std::function<std::string(std::size_t)>& extra) {
  std::string csv = fmt::format(
      "md,coil_north_m,coil_east_m,coil_tvd_m,coil_sigma_m,rel_north_m,rel_east_m,rel_down_m,sigma_north_m,"
      "sigma_east_m,sigma_down_m,cov_ne_m2,cov_nd_m2,cov_ed_m2{}\n",
      extra_header);
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    const PathFix& f = fixes[i];
    const Eigen::Matrix3d& C = f.rel_covariance_N;
    // {} is the shortest text that reads back as the same double.
    csv += fmt::format("{},{:.6f},{:.6f},{:.6f},{},{}{}\n", f.md_text.empty() ? fmt::format("{}", f.md_m) : f.md_text,
                       f.coil_N[0], f.coil_N[1], f.coil_N[2], f.coil_sigma_m, relative_cells(f.rel_N, C),
                       extra ? extra(i) : "");
  }
  return csv;
}

}  // namespace

std::string path_fixes_to_csv(const std::vector<PathFix>& fixes) { return fixes_csv(fixes, "", {}); }

std::string path_fixes_to_csv(const std::vector<PathFix>& fixes, const std::vector<FixVerdict>& verdicts) {
  if (verdicts.size() != fixes.size())
    throw ArgumentError(fmt::format("path_fixes_to_csv: {} verdicts for {} fixes", verdicts.size(), fixes.size()));
  return fixes_csv(fixes, ",used,normalised_residual,reason", [&](std::size_t i) {
    const FixVerdict& v = verdicts[i];
    return fmt::format(",{},{},{}", v.used ? 1 : 0,
                       std::isfinite(v.normalised_residual) ? fmt::format("{:.4g}", v.normalised_residual) : "",
                       csv_field(v.reason));
  });
}

std::vector<PathFix> read_path_fixes(const std::filesystem::path& path, const StationUnits& units) {
  return parse_path_fixes(csv::read_csv_text(path, kMaxFixesBytes), path.string(), units);
}

}  // namespace hddcal
