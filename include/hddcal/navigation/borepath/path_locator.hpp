// The point of a minimum-curvature path nearest a point in space, for many points against one
// path (every station of a bore against its plan, each new station of a live job).
//
// The path's courses are grouped in blocks of consecutive stations, each with a sphere that
// holds every point of its arcs (an arc's points lie within half its length of one of its
// ends). A query visits the blocks nearest first and leaves out every block whose sphere lies
// farther than the best point found so far; within a block, each course's arc is sampled 16
// times unless it too cannot hold a nearer point, and the best sample is refined by a
// golden-section search (the distance is unimodal within an arc). A query costs
// O(B log B + b) for B blocks and the b stations of the blocks visited: about √n per query for n
// stations where a plain scan of every course was n.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "hddcal/core/error_model.hpp"
#include "hddcal/navigation/borepath/bore_path.hpp"

namespace hddcal {

class PathLocator {
 public:
  /// Over `stations` (md ascending, m) at `positions_N` (minimum_curvature's, m), both kept by
  /// reference: they must outlive the locator. Throws ArgumentError for fewer than two stations
  /// or a position count not the stations'.
  PathLocator(const std::vector<BoreStation>& stations, const std::vector<Eigen::Vector3d>& positions_N);

  /// The path's point nearest `x_N` (N, m).
  PathPoint closest(const Eigen::Vector3d& x_N) const;

  const std::vector<BoreStation>& stations() const { return *stations_; }
  const std::vector<Eigen::Vector3d>& positions_N() const { return *positions_; }

 private:
  struct Block {
    std::size_t first = 0, last = 0;  ///< its stations (courses first+1 … last)
    Eigen::Vector3d center_N = Eigen::Vector3d::Zero();
    double radius_m = 0.0;  ///< every point of its arcs within this of the center
  };
  const std::vector<BoreStation>* stations_;
  const std::vector<Eigen::Vector3d>* positions_;
  std::vector<Block> blocks_;
  double step_m_ = 0.0;  ///< the longest course over the samples per course
};

/// The point of the path through `stations` (positions from minimum_curvature) closest to `x`
/// (m, N): PathLocator's, for one point.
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

/// The offset of `position_N` (covariance `covariance_N`, m²) from the plan `plan` locates
/// (the same origin as the station's).
PlanDeviation deviation_from_plan(const PathLocator& plan, const Eigen::Vector3d& position_N,
                                  const Eigen::Matrix3d& covariance_N);
/// The same through `plan` at `plan_positions_N`, for one point.
PlanDeviation deviation_from_plan(const std::vector<BoreStation>& plan, const std::vector<Eigen::Vector3d>& plan_positions_N,
                                  const Eigen::Vector3d& position_N, const Eigen::Matrix3d& covariance_N);

}  // namespace hddcal
