#include "hddcal/sensor_model.hpp"

#include <fmt/format.h>

#include <cmath>

#include "hddcal/errors.hpp"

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

std::vector<StepPrediction> predict_steps(const Calibration& cal, const Recording& rec) {
  const auto roll = rec.steps_of(Rotation::Roll), azimuth = rec.steps_of(Rotation::Azimuth);
  if (cal.roll_angles_deg.size() != roll.size() || cal.azimuth_angles_deg.size() != azimuth.size())
    throw ArgumentError(fmt::format(
        "the calibration (method {}) has {} roll and {} azimuth step angles, the recording {} and {}: "
        "predictions need the fitted step angles of this recording",
        cal.method, cal.roll_angles_deg.size(), cal.azimuth_angles_deg.size(), roll.size(), azimuth.size()));
  std::vector<const TriadCalibration*> triads;
  for (const auto& t : rec.triads) {
    const TriadCalibration* c = cal.find(t.name);
    if (!c || !c->field_W)
      throw ArgumentError(fmt::format("the calibration has no {} for triad {}", c ? "field in W" : "entry", t.name));
    triads.push_back(c);
  }
  const Eigen::Vector2d tilt = cal.tilt_deg ? turntable_tilt_rad(*cal.tilt_deg) : Eigen::Vector2d::Zero();
  std::vector<StepPrediction> out(rec.steps.size());
  auto fill = [&](std::size_t step, auto&& field_H_of) {
    for (const TriadCalibration* t : triads) {
      const Eigen::Vector3d f_H = field_H_of(*t->field_W);
      out[step].field_H.push_back(f_H);
      out[step].reading.push_back(sensor_reading(t->angles_rad.data(), t->offset.data(), f_H));
    }
  };
  for (std::size_t s = 0; s < roll.size(); ++s)
    fill(roll[s], [&](const Eigen::Vector3d& f_W) { return roll_field_H(deg2rad(cal.roll_angles_deg[s]), f_W); });
  for (std::size_t s = 0; s < azimuth.size(); ++s)
    fill(azimuth[s], [&](const Eigen::Vector3d& f_W) {
      return azimuth_field_H(deg2rad(cal.azimuth_angles_deg[s]), tilt[0], tilt[1], f_W);
    });
  return out;
}

}  // namespace hddcal
