#include "hddcal/estimation/step_prediction.hpp"

#include <fmt/format.h>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/sensor_model.hpp"

namespace hddcal {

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
