#include "hddcal/calibration.hpp"

#include "hddcal/errors.hpp"
#include "hddcal/rotation.hpp"

namespace hddcal {

Eigen::Matrix3d TriadCalibration::C_sensor_housing() const {
  return misalignment_matrix(angles_rad[0], angles_rad[1], angles_rad[2]);
}

Eigen::Vector3d TriadCalibration::to_housing(const Eigen::Vector3d& m) const {
  return C_sensor_housing().transpose() * (m - offset);
}

Eigen::Vector3d TriadCalibration::sigma_rad() const {
  return covariance.diagonal().head<3>().cwiseMax(0.0).cwiseSqrt();
}

const TriadCalibration* Calibration::find(const std::string& name) const {
  for (const auto& t : triads)
    if (t.triad.name == name) return &t;
  return nullptr;
}

const TriadCalibration& Calibration::triad(const std::string& name) const {
  if (const auto* t = find(name)) return *t;
  throw ArgumentError("the calibration has no triad '" + name + "'");
}

}  // namespace hddcal
