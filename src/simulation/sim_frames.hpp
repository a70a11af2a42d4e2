// Private: the simulators' frames, built from Eigen::AngleAxis (active rotations), transposed
// where a passive one is meant, and never from the estimators' rotation helpers.
#pragma once

#include <Eigen/Geometry>

namespace hddcal::detail {

/// C_sensor_housing for azimuth γ, pitch δ, roll ε (rad): z, then y, then x, passive.
inline Eigen::Matrix3d sensor_from_housing(const Eigen::Vector3d& gde) {
  return (Eigen::AngleAxisd(gde[2], Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(gde[1], Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(gde[0], Eigen::Vector3d::UnitZ()))
      .toRotationMatrix()
      .transpose();
}

/// C_housing_nav of a unit at azimuth A, pitch P, roll R (rad): f_H = Tx(R) Ty(P) Tz(A) f_N.
inline Eigen::Matrix3d housing_from_nav(double A, double P, double R) {
  return (Eigen::AngleAxisd(A, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(P, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(R, Eigen::Vector3d::UnitX()))
      .toRotationMatrix()
      .transpose();
}

}  // namespace hddcal::detail
