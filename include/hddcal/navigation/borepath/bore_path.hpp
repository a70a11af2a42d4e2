// The bore path from survey stations by minimum curvature, and its deviation from a plan.
//
// Source: the minimum-curvature method (Taylor & Mason 1972; SPE 84246 for its numerics):
// between two stations the path is the circular arc tangent to both station directions.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "hddcal/core/error_model.hpp"

namespace hddcal {

/// The unit tangent of the bore in N (north, east, down) at inclination `inclination_rad`
/// (from the vertical) and azimuth `azimuth_rad` (clockwise from North).
Eigen::Vector3d bore_tangent(double inclination_rad, double azimuth_rad);

/// The "high side" unit vector ∂t/∂I (up, across the bore, in its vertical plane) and the
/// "right" unit vector (horizontal, to the right of the direction of travel), in N.
Eigen::Vector3d bore_high_side(double inclination_rad, double azimuth_rad);
Eigen::Vector3d bore_right(double azimuth_rad);

/// Minimum-curvature positions of `stations` in N (m), relative to the first station.
std::vector<Eigen::Vector3d> minimum_curvature(const std::vector<BoreStation>& stations);

/// A point of a minimum-curvature path: its measured depth, position (N, m) and tangent.
struct PathPoint {
  double md_m = 0.0;
  Eigen::Vector3d position_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d tangent_N = Eigen::Vector3d::UnitZ();
};

/// The point at measured depth `md_m` of the path through `stations` (positions from
/// minimum_curvature), on the arc of its course; clamped to the first and last station.
PathPoint point_at_md(const std::vector<BoreStation>& stations, const std::vector<Eigen::Vector3d>& positions_N,
                      double md_m);

/// The constant-curvature turn from a point with direction `t` onto a target `d` ahead of it
/// (N, m): the circular arc tangent to t through the target. It turns by 2θ (θ between t and
/// d) over |d| θ / sin θ, and arrives along t reflected in d̂. Its toolface is the direction of
/// the turn across the hole from the high side, clockwise looking down the hole (0 build, 90
/// right, 180 drop, 270 left).
struct ConstantTurn {
  double dogleg_deg_per_30m = 0.0;
  double length_m = 0.0;        ///< the arc's length
  double toolface_deg = 0.0;
  std::string turn;             ///< "build and turn right", "drop", "hold", …
  Eigen::Vector3d arrive_N = Eigen::Vector3d::UnitX();  ///< the direction at the target
};
/// `t` a unit direction (N); `right`, `up` its right and high side; `d` the target less the point.
ConstantTurn constant_turn(const Eigen::Vector3d& t, const Eigen::Vector3d& right, const Eigen::Vector3d& up,
                           const Eigen::Vector3d& d);

/// How far an md may lie beyond a path's first or last station and be taken as that end (m):
/// two files' md written to different decimals (a survey's to 0.1 mm, a log's or a fix's to
/// 1 mm) differ by their rounding.
inline constexpr double kMdRoundingM = 1e-3;

/// Where `md_m` falls among `stations` (md increasing): the stations before and after it and the
/// weight of the second (0…1; linear in md), clamped to the first and last station.
struct MdBracket {
  std::size_t k0 = 0, k1 = 0;
  double w = 0.0;
};
MdBracket md_bracket(const std::vector<BoreStation>& stations, double md_m);



}  // namespace hddcal
