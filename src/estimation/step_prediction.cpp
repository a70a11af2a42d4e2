#include "hddcal/estimation/step_prediction.hpp"

#include <fmt/format.h>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/sensor_model.hpp"

namespace hddcal {

std::vector<StepPrediction> predict_steps(const Calibration& cal, const Recording& rec) {
  if (cal.model != Model::Rotations)
    throw ArgumentError("the general model's steps have their own pointings: predictions need the rotations model");
  std::size_t angles = 0;
  for (const auto& f : cal.step_fits) angles += f.angle_deg.has_value();
  const std::size_t turns = rec.steps_of(StepKind::Roll).size() + rec.steps_of(StepKind::Azimuth).size();
  if (cal.step_fits.size() != rec.steps.size() || angles != turns)
    throw ArgumentError(fmt::format(
        "the calibration (method {}) has {} fitted step angles, the recording {} roll and azimuth steps: "
        "predictions need the fitted step angles of this recording",
        to_string(cal.method), angles, turns));
  std::vector<const TriadCalibration*> triads;
  for (const auto& t : rec.triads) {
    const TriadCalibration* c = cal.find(t.name);
    if (!c || !c->field_W)
      throw ArgumentError(fmt::format("the calibration has no {} for triad {}", c ? "field in W" : "entry", t.name));
    triads.push_back(c);
  }
  const Eigen::Vector2d tilt = cal.tilt_deg ? turntable_tilt_rad(*cal.tilt_deg) : Eigen::Vector2d::Zero();
  std::vector<StepPrediction> out(rec.steps.size());
  for (std::size_t i = 0; i < rec.steps.size(); ++i) {
    const StepKind kind = rec.steps[i].rotation;
    const std::optional<double>& angle_deg = cal.step_fits[i].angle_deg;
    if (kind == StepKind::Static || !angle_deg) continue;
    for (const TriadCalibration* t : triads) {
      const Eigen::Vector3d f_H = kind == StepKind::Roll
                                      ? roll_field_H(deg2rad(*angle_deg), *t->field_W)
                                      : azimuth_field_H(deg2rad(*angle_deg), tilt[0], tilt[1], *t->field_W);
      out[i].field_H.push_back(f_H);
      out[i].reading.push_back(sensor_reading(t->angles_rad.data(), t->offset.data(), f_H));
    }
  }
  return out;
}

}  // namespace hddcal
