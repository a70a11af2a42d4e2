#include "hddcal/core/pointing.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "hddcal/core/rotation.hpp"

namespace hddcal {

Eigen::Vector3d pointing_in_nav(const Eigen::Vector3d& gravity_H, const Eigen::Vector3d& field_H) {
  const Eigen::Vector3d down = gravity_H.normalized();
  const Eigen::Vector3d east = down.cross(field_H).normalized();
  const Eigen::Vector3d north = east.cross(down);
  return {north[0], east[0], down[0]};  // e_x of H in N
}

double pointing_spread_deg(const std::vector<Eigen::Vector3d>& pointing) {
  if (pointing.size() < 2) return 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& x : pointing) mean += x;
  mean /= static_cast<double>(pointing.size());
  Eigen::Vector3d var = Eigen::Vector3d::Zero();
  for (const auto& x : pointing) var += (x - mean).cwiseAbs2();
  var /= static_cast<double>(pointing.size() - 1);
  return rad2deg(var.cwiseSqrt().norm());
}

}  // namespace hddcal
