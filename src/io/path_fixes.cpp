#include "hddcal/io/path_fixes.hpp"
#include "hddcal/io/bore_stations_csv.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <array>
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

std::vector<PathFix> parse_path_fixes(std::string_view text, const std::string& source, const StationUnits& units) {
  const csv::Table t = csv::parse(text, source);
  const auto& h = t.header;
  const auto col = [&](const char* name) { return csv::required_column(h, {name}, source); };
  const std::size_t md = col("md");
  const std::array<std::size_t, 3> coil{col("coil_north_m"), col("coil_east_m"), col("coil_tvd_m")};
  const std::array<std::size_t, 3> rel{col("rel_north_m"), col("rel_east_m"), col("rel_down_m")};
  const std::array<std::size_t, 3> sigma{col("sigma_north_m"), col("sigma_east_m"), col("sigma_down_m")};
  const std::array<std::size_t, 3> cov{col("cov_ne_m2"), col("cov_nd_m2"), col("cov_ed_m2")};
  const auto coil_sigma = csv::find_column(h, {"coil_sigma_m"});
  std::vector<PathFix> out;
  for (const auto& r : t.rows) {
    const auto num = [&](std::size_t c, const char* what) {
      return csv::parse_number(r.fields[c], source, r.line, r.positions[c], what);
    };
    const auto position = [&](std::size_t c, const char* what) {
      const double v = num(c, what);
      if (std::abs(v) > kMaxPositionM)
        throw InputError(source, r.line, r.positions[c], fmt::format("{} {:g} m lies beyond 100 km", what, v));
      return v;
    };
    PathFix f;
    f.source = source;
    f.line = static_cast<int>(r.line);
    f.md_column = static_cast<int>(r.positions[md]);
    f.md_text = std::string(r.fields[md]);
    f.md_m = position(md, "the measured depth") * units.depth_to_m;
    for (int a = 0; a < 3; ++a) {
      f.coil_N[a] = position(coil[static_cast<std::size_t>(a)], "the coil's position");
      f.rel_N[a] = position(rel[static_cast<std::size_t>(a)], "the relative position");
      const std::size_t c = sigma[static_cast<std::size_t>(a)];
      const double s = num(c, "a σ");
      if (!(s > 0 && s < kMaxSigmaM))
        throw InputError(source, r.line, r.positions[c], fmt::format("a σ lies in (0, 1000) m, not {:g}", s));
      f.rel_covariance_N(a, a) = s * s;
    }
    if (f.rel_N.norm() > kMaxTrackingRangeM)
      throw InputError(source, r.line, r.positions[rel[0]],
                       fmt::format("the coil {:.4g} m from the unit lies beyond a tracker's reach ({:g} m): "
                                   "lengths in mm or ft instead of m?",
                                   f.rel_N.norm(), kMaxTrackingRangeM));
    const std::array<std::pair<int, int>, 3> off{{{0, 1}, {0, 2}, {1, 2}}};
    for (std::size_t i = 0; i < 3; ++i) {
      const auto [x, y] = off[i];
      f.rel_covariance_N(x, y) = f.rel_covariance_N(y, x) = num(cov[i], "a covariance");
    }
    if (Eigen::LLT<Eigen::Matrix3d>(f.rel_covariance_N).info() != Eigen::Success)
      throw InputError(source, r.line, r.positions[cov[0]],
                       "the relative position's covariance is not positive definite (|cov| ≥ the σ's product)");
    if (coil_sigma) {
      f.coil_sigma_m = num(*coil_sigma, "the coil's σ");
      if (!(f.coil_sigma_m >= 0 && f.coil_sigma_m < kMaxSigmaM))
        throw InputError(source, r.line, r.positions[*coil_sigma],
                         fmt::format("the coil's σ lies in [0, 1000) m, not {:g}", f.coil_sigma_m));
    }
    out.push_back(std::move(f));
  }
  if (out.empty()) throw InputError(source, h.line, 1, "no fix: at least one row");
  return out;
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
    csv += fmt::format("{},{:.6f},{:.6f},{:.6f},{},{:.6f},{:.6f},{:.6f},{},{},{},{},{},{}{}\n",
                       f.md_text.empty() ? fmt::format("{}", f.md_m) : f.md_text, f.coil_N[0], f.coil_N[1],
                       f.coil_N[2], f.coil_sigma_m, f.rel_N[0], f.rel_N[1], f.rel_N[2], std::sqrt(C(0, 0)),
                       std::sqrt(C(1, 1)), std::sqrt(C(2, 2)), C(0, 1), C(0, 2), C(1, 2), extra ? extra(i) : "");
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
