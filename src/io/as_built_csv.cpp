#include "hddcal/io/as_built_csv.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>

#include "hddcal/core/errors.hpp"
#include "io/csv.hpp"

namespace hddcal {
namespace {

constexpr std::uintmax_t kMaxAsBuiltBytes = std::uintmax_t{16} << 20;
constexpr double kMaxPositionM = 100e3;  ///< a point beyond 100 km is no line beside a bore
constexpr double kMaxSigmaM = 100.0;     ///< a point known to worse than 100 m says nothing

}  // namespace

AsBuiltLine parse_as_built(std::string_view text, const std::string& source, std::optional<double> sigma_m) {
  const csv::Table t = csv::parse(text, source);
  const auto& h = t.header;
  const std::array<std::size_t, 3> c{csv::required_column(h, {"north_m"}, source), csv::required_column(h, {"east_m"}, source),
                                     csv::required_column(h, {"tvd_m"}, source)};
  const auto all = csv::find_column(h, {"sigma_m"});
  const std::array<std::optional<std::size_t>, 3> axis{csv::find_column(h, {"sigma_north_m"}), csv::find_column(h, {"sigma_east_m"}),
                                                       csv::find_column(h, {"sigma_tvd_m"})};
  const bool per_axis = axis[0] && axis[1] && axis[2];
  if (!all && !per_axis && !sigma_m)
    throw InputError(source, h.line, 1, "no σ: give a sigma_m column (or sigma_north_m, sigma_east_m, sigma_tvd_m), or the σ of the line");
  if (sigma_m && !(*sigma_m > 0 && *sigma_m < kMaxSigmaM)) throw ArgumentError("the as-built line's σ lies in (0, 100) m");
  AsBuiltLine out;
  out.name = std::filesystem::path(source).stem().string();
  for (const auto& r : t.rows) {
    Eigen::Vector3d p, s;
    for (std::size_t a = 0; a < 3; ++a) {
      const double v = csv::parse_number(r.fields[c[a]], source, r.line, r.positions[c[a]], h.names[c[a]].c_str());
      if (std::abs(v) > kMaxPositionM)
        throw InputError(source, r.line, r.positions[c[a]], fmt::format("{:g} m lies beyond 100 km", v));
      p[static_cast<Eigen::Index>(a)] = v;
      const std::optional<std::size_t> sc = per_axis ? axis[a] : all;
      double sv = sigma_m.value_or(0.0);
      if (sc) {
        sv = csv::parse_number(r.fields[*sc], source, r.line, r.positions[*sc], "a σ");
        if (!(sv > 0 && sv < kMaxSigmaM))
          throw InputError(source, r.line, r.positions[*sc], fmt::format("a σ lies in (0, 100) m, not {:g}", sv));
      }
      s[static_cast<Eigen::Index>(a)] = sv;
    }
    if (!out.points_N.empty() && (p - out.points_N.back()).norm() < 1e-6)
      throw InputError(source, r.line, 1, "the same point as the line before: a line's points are distinct");
    out.points_N.push_back(p);
    out.sigma_N.push_back(s);
  }
  if (out.points_N.size() < 2) throw InputError(source, h.line, 1, "an as-built line needs two points or more");
  return out;
}

AsBuiltLine read_as_built(const std::filesystem::path& path, std::optional<double> sigma_m) {
  return parse_as_built(csv::read_csv_text(path, kMaxAsBuiltBytes), path.string(), sigma_m);
}

}  // namespace hddcal
