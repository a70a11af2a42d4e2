// A bore path as hddcal wrote it (PATH.csv of `path`, `job`, `intersect`): per station its md,
// direction, position and covariance, taken as they are (a fused path's, conditioned on its
// fixes), with no model behind them.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "hddcal/core/error_model.hpp"

namespace hddcal {

struct WrittenPath {
  std::vector<BoreStation> stations;          ///< md (m), drilling inclination, true azimuth
  std::vector<Eigen::Vector3d> position_N;    ///< north, east, TVD (m)
  std::vector<Eigen::Matrix3d> covariance_N;  ///< m²
};

}  // namespace hddcal
