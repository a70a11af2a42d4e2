// What a calibration predicts at the steps of its procedure: the field in H and the reading of
// every triad (the report's expected curves and residuals).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "hddcal/core/calibration.hpp"
#include "hddcal/core/recording.hpp"

namespace hddcal {

/// What the model expects at one step of a recording, per triad (Recording::triads order).
struct StepPrediction {
  std::vector<Eigen::Vector3d> field_H;  ///< f_H (unit), housing frame
  std::vector<Eigen::Vector3d> reading;  ///< m = C f_H + o (unit), sensor frame
};

/// The model's expectation at every roll and azimuth step of `recording` (parallel to
/// recording.steps; static steps get empty vectors), from the calibration's fitted step
/// angles, fields in W and turntable tilt. Throws ArgumentError when the calibration lacks
/// them (the paper's method fits no step angles) or does not match the recording's triads
/// and steps.
std::vector<StepPrediction> predict_steps(const Calibration& calibration, const Recording& recording);

}  // namespace hddcal
