#include "hddcal/io/path_csv.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "io/csv.hpp"

namespace hddcal {
namespace {

constexpr std::uintmax_t kMaxWrittenPathBytes = std::uintmax_t{64} << 20;
constexpr double kMaxWrittenPositionM = 100e3;

}  // namespace

WrittenPath parse_path_csv(std::string_view text, const std::string& source, double depth_to_m) {
  const csv::Table t = csv::parse(text, source);
  const auto& h = t.header;
  const auto col = [&](const char* name) { return csv::required_column(h, {name}, source); };
  const std::size_t md = col("md"), inc = col("inclination_deg"), az = col("azimuth_true_deg");
  const std::array<std::size_t, 3> p{col("north_m"), col("east_m"), col("tvd_m")};
  const std::array<std::size_t, 6> c{col("nn_m2"), col("ee_m2"), col("vv_m2"), col("ne_m2"), col("nv_m2"), col("ev_m2")};
  WrittenPath out;
  for (const auto& r : t.rows) {
    const auto num = [&](std::size_t k) { return csv::parse_number(r.fields[k], source, r.line, r.positions[k], h.names[k].c_str()); };
    BoreStation s;
    s.md_text = std::string(r.fields[md]);
    s.md_m = num(md) * depth_to_m;
    if (!(s.md_m >= 0 && s.md_m <= kMaxWrittenPositionM))
      throw InputError(source, r.line, r.positions[md], "an md lies within 0–100 km");
    if (!out.stations.empty() && !(s.md_m > out.stations.back().md_m))
      throw InputError(source, r.line, r.positions[md], "the md must increase from station to station");
    const double i = num(inc), a = num(az);
    if (!(i >= 0 && i <= 180)) throw InputError(source, r.line, r.positions[inc], "an inclination lies in 0…180°");
    if (!(a >= -360 && a <= 720)) throw InputError(source, r.line, r.positions[az], "an azimuth lies in 0…360°");
    s.inclination_rad = deg2rad(i), s.azimuth_rad = wrap_2pi(deg2rad(a));
    Eigen::Vector3d x;
    for (std::size_t k = 0; k < 3; ++k) {
      x[static_cast<Eigen::Index>(k)] = num(p[k]);
      if (std::abs(x[static_cast<Eigen::Index>(k)]) > kMaxWrittenPositionM)
        throw InputError(source, r.line, r.positions[p[k]], "a position lies within 100 km");
    }
    Eigen::Matrix3d C;
    C << num(c[0]), num(c[3]), num(c[4]), num(c[3]), num(c[1]), num(c[5]), num(c[4]), num(c[5]), num(c[2]);
    const double scale = std::max(C.diagonal().maxCoeff(), 1e-30);
    if (!(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C).eigenvalues().minCoeff() >= -1e-6 * scale))
      throw InputError(source, r.line, r.positions[c[0]], "the covariance is not positive semi-definite");
    out.stations.push_back(std::move(s));
    out.position_N.push_back(x);
    out.covariance_N.push_back(C);
  }
  if (out.stations.size() < 2) throw InputError(source, h.line, 1, "a path needs two stations or more");
  return out;
}

WrittenPath read_path_csv(const std::filesystem::path& path, double depth_to_m) {
  return parse_path_csv(csv::read_csv_text(path, kMaxWrittenPathBytes), path.string(), depth_to_m);
}

}  // namespace hddcal
