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

/// The point of the path through `stations` (positions from minimum_curvature) closest to `x`
/// (m, N): the best of 16 samples of every course's arc, refined by a golden-section search.
PathPoint closest_point(const std::vector<BoreStation>& stations, const std::vector<Eigen::Vector3d>& positions_N,
                        const Eigen::Vector3d& x_N);

/// A station's offset from a designed path, in the plan's frame at the closest plan point.
struct PlanDeviation {
  double plan_md_m = 0.0;  ///< measured depth of the closest point of the plan
  double distance_m = 0.0; ///< |station − plan point|
  double high_m = 0.0;     ///< above (+) or below (−) the plan, across the bore
  double right_m = 0.0;    ///< right (+) or left (−) of the plan, looking along the bore
  double along_m = 0.0;    ///< ahead (+) of the closest point, along the plan's tangent
  double sigma_high_m = 0.0, sigma_right_m = 0.0;  ///< the station's 1σ in those directions
};

/// The offset of `position_N` (covariance `covariance_N`, m²) from the plan through
/// `plan` (positions `plan_positions_N`, the same origin as the station's).
PlanDeviation deviation_from_plan(const std::vector<BoreStation>& plan, const std::vector<Eigen::Vector3d>& plan_positions_N,
                                  const Eigen::Vector3d& position_N, const Eigen::Matrix3d& covariance_N);

}  // namespace hddcal
