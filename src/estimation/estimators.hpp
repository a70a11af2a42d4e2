// Internal, shared with the layers above (simulation's Monte Carlo evaluates the Cramér–Rao
// bound at its truth, in the rotations model's parameter layout): the estimators behind
// calibrate() (estimation/calibrate.hpp), the one public entry, which validates the options and
// refuses a result no sensor can have. The library's tests and benchmarks call them directly.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "hddcal/core/calibration.hpp"
#include "hddcal/core/recording.hpp"
#include "hddcal/estimation/ml_calibrator.hpp"
#include "hddcal/estimation/paper_calibrator.hpp"

namespace hddcal {

/// Parameters of the rotations model, all angles in radians (the layout of the Cramér–Rao
/// bound's truth).
struct MlParameters {
  std::vector<Eigen::Vector3d> angles;   ///< per triad [γ, δ, ε]
  std::vector<Eigen::Vector3d> offsets;  ///< per triad, unit
  std::vector<Eigen::Vector3d> fields;   ///< per triad, field in W ([0,0,g] for acc)
  std::vector<double> roll, azimuth;     ///< step angles, parallel to steps_of()
  Eigen::Vector2d tilt = Eigen::Vector2d::Zero();
};

/// True when `calibrate_ml` uses the general model for this recording and these options.
bool uses_general_model(const Recording& recording, const MlOptions& options = {});

/// The general model alone (what calibrate_ml calls when uses_general_model): every shot an
/// orientation shared as the procedure shares it (a pointing per roll group, a free rotation
/// per static shot, the turntable for an azimuth turn), scalar errors where asked. Without an
/// azimuth turn the roll misalignments are relative to the accelerometer
/// (Calibration::roll_reference).
Calibration calibrate_general(const Recording& recording, const MlOptions& options = {});

/// Fits the ml model. Throws ObservabilityError when the recording cannot determine the
/// parameters, SolverError when the solver fails.
Calibration calibrate_ml(const Recording& recording, const MlOptions& options = {});

/// Cramér–Rao bound (rad²) of the angles [γ_k, δ_k, ε_k for every triad, in triad order] at
/// `truth`, with noise σ per triad (`sigma`, unit): the angle block of the inverse Fisher
/// information of the ml model, every other parameter marginalised. No unbiased estimator of
/// the model has a smaller covariance. Throws ObservabilityError if the information is singular.
Eigen::MatrixXd cramer_rao_angles(const Recording& recording, const MlParameters& truth,
                                  const std::vector<double>& sigma, bool estimate_tilt = true);

/// Fits each triad to the paper's criteria. Throws ObservabilityError when the recording lacks
/// a full roll or azimuth turn, SolverError when a fit fails.
Calibration calibrate_paper(const Recording& recording, const PaperOptions& options = {});

}  // namespace hddcal
