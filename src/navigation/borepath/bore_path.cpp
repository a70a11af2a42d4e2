#include "hddcal/navigation/borepath/bore_path.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"

namespace hddcal {

namespace {

/// Below this dogleg (rad) the arc's ratio factors take their series (relative error < 1e-16).
constexpr double kSmallDogleg = 1e-4;

/// The dogleg between two unit tangents (rad), stable near 0 and π.
double dogleg(const Eigen::Vector3d& t1, const Eigen::Vector3d& t2) {
  return 2.0 * std::atan2((t2 - t1).norm(), (t2 + t1).norm());
}

/// The displacement along the arc from t1 to t2 (course length `length`), after a fraction
/// `f` of it: ∫ t ds with t the great-circle interpolation of the tangents.
Eigen::Vector3d arc_displacement(const Eigen::Vector3d& t1, const Eigen::Vector3d& t2, double length, double f) {
  const double beta = dogleg(t1, t2);
  if (beta < kSmallDogleg) {
    // t(s) ≈ t1 + (t2 − t1) s/L: the integral of the linear blend.
    return length * (f * t1 + 0.5 * f * f * (t2 - t1));
  }
  const double phi = f * beta;
  const double k = length / (beta * std::sin(beta));
  return k * ((std::cos(beta - phi) - std::cos(beta)) * t1 + (1.0 - std::cos(phi)) * t2);
}

Eigen::Vector3d arc_tangent(const Eigen::Vector3d& t1, const Eigen::Vector3d& t2, double f) {
  const double beta = dogleg(t1, t2);
  if (beta < kSmallDogleg) return (t1 + f * (t2 - t1)).normalized();
  return ((std::sin((1.0 - f) * beta) * t1 + std::sin(f * beta) * t2) / std::sin(beta)).normalized();
}

}  // namespace

Eigen::Vector3d bore_tangent(double inc, double az) {
  return {std::sin(inc) * std::cos(az), std::sin(inc) * std::sin(az), std::cos(inc)};
}

Eigen::Vector3d bore_high_side(double inc, double az) {
  return {std::cos(inc) * std::cos(az), std::cos(inc) * std::sin(az), -std::sin(inc)};
}

Eigen::Vector3d bore_right(double az) { return {-std::sin(az), std::cos(az), 0.0}; }

std::vector<Eigen::Vector3d> minimum_curvature(const std::vector<BoreStation>& s) {
  std::vector<Eigen::Vector3d> p(s.size(), Eigen::Vector3d::Zero());
  for (std::size_t k = 1; k < s.size(); ++k) {
    const Eigen::Vector3d t1 = bore_tangent(s[k - 1].inclination_rad, s[k - 1].azimuth_rad);
    const Eigen::Vector3d t2 = bore_tangent(s[k].inclination_rad, s[k].azimuth_rad);
    p[k] = p[k - 1] + arc_displacement(t1, t2, s[k].md_m - s[k - 1].md_m, 1.0);
  }
  return p;
}

PathPoint point_at_md(const std::vector<BoreStation>& s, const std::vector<Eigen::Vector3d>& p, double md) {
  if (s.empty() || s.size() != p.size()) throw ArgumentError("point_at_md: one position per station needed");
  PathPoint out;
  if (md <= s.front().md_m || s.size() == 1) {
    out.md_m = s.front().md_m;
    out.position_N = p.front();
    out.tangent_N = bore_tangent(s.front().inclination_rad, s.front().azimuth_rad);
    return out;
  }
  const auto it = std::lower_bound(s.begin(), s.end(), md, [](const BoreStation& a, double m) { return a.md_m < m; });
  if (it == s.end()) {
    out.md_m = s.back().md_m;
    out.position_N = p.back();
    out.tangent_N = bore_tangent(s.back().inclination_rad, s.back().azimuth_rad);
    return out;
  }
  const std::size_t k = static_cast<std::size_t>(it - s.begin());
  const Eigen::Vector3d t1 = bore_tangent(s[k - 1].inclination_rad, s[k - 1].azimuth_rad);
  const Eigen::Vector3d t2 = bore_tangent(s[k].inclination_rad, s[k].azimuth_rad);
  const double length = s[k].md_m - s[k - 1].md_m;
  const double f = (md - s[k - 1].md_m) / length;
  out.md_m = md;
  out.position_N = p[k - 1] + arc_displacement(t1, t2, length, f);
  out.tangent_N = arc_tangent(t1, t2, f);
  return out;
}

MdBracket md_bracket(const std::vector<BoreStation>& st, double md) {
  if (st.empty()) throw ArgumentError("md_bracket: no stations");
  MdBracket b;
  const auto it = std::lower_bound(st.begin(), st.end(), md, [](const BoreStation& s, double m) { return s.md_m < m; });
  b.k1 = std::min<std::size_t>(static_cast<std::size_t>(it - st.begin()), st.size() - 1);
  b.k0 = b.k1 > 0 ? b.k1 - 1 : 0;
  const double span = st[b.k1].md_m - st[b.k0].md_m;
  b.w = span > 0 ? std::clamp((md - st[b.k0].md_m) / span, 0.0, 1.0) : 1.0;
  return b;
}

ConstantTurn constant_turn(const Eigen::Vector3d& t, const Eigen::Vector3d& right, const Eigen::Vector3d& up,
                           const Eigen::Vector3d& d) {
  ConstantTurn c;
  const double len = d.norm();
  c.arrive_N = t;
  c.turn = "hold";
  if (!(len > 0)) return c;
  const Eigen::Vector3d u = d / len;
  const double theta = std::acos(std::clamp(t.dot(u), -1.0, 1.0));
  c.length_m = theta > 1e-9 ? len * theta / std::sin(theta) : len;
  c.dogleg_deg_per_30m = rad2deg(2 * theta) / c.length_m * 30.0;
  c.arrive_N = 2 * t.dot(u) * u - t;
  const Eigen::Vector3d across = d - d.dot(t) * t;  // the turn's direction across the hole
  if (theta < 1e-6 || !(across.norm() > 1e-9 * len)) return c;
  c.toolface_deg = rad2deg(wrap_2pi(std::atan2(across.dot(right), across.dot(up))));
  const double tf = c.toolface_deg;
  const std::string vertical = (tf < 67.5 || tf > 292.5) ? "build" : (tf > 112.5 && tf < 247.5) ? "drop" : "";
  const std::string side = (tf > 22.5 && tf < 157.5) ? "turn right" : (tf > 202.5 && tf < 337.5) ? "turn left" : "";
  c.turn = !vertical.empty() && !side.empty() ? vertical + " and " + side : vertical.empty() ? side : vertical;
  return c;
}

}  // namespace hddcal
