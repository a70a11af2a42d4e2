#include "hddcal/core/sensor_model.hpp"

#include <fmt/format.h>

#include <cmath>

#include "hddcal/core/errors.hpp"

namespace hddcal {

Eigen::Vector2d turntable_axis_deg(const Eigen::Vector2d& tilt) {
  const Eigen::Vector3d axis = (Tx(tilt[0]) * Ty(tilt[1])).transpose() * Eigen::Vector3d::UnitZ();
  return {rad2deg(std::asin(axis[0])), rad2deg(std::asin(axis[1]))};
}

Eigen::Vector2d turntable_tilt_rad(const Eigen::Vector2d& axis_deg) {
  // Θᵀ e_z = [sin τy cos τx, −sin τx, cos τy cos τx] (expand Ty(τy)ᵀ Tx(τx)ᵀ e_z).
  const double tx = -std::asin(std::sin(deg2rad(axis_deg[1])));
  return {tx, std::asin(std::sin(deg2rad(axis_deg[0])) / std::cos(tx))};
}

}  // namespace hddcal
