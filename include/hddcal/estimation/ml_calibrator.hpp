// The maximum-likelihood misalignment calibration (method "ml", the default): its options.
// calibrate() (estimation/calibrate.hpp) is the one entry; the estimator itself is internal.
//
// One joint fit of every triad of the unit to the whole procedure, solved with Ceres'
// Levenberg–Marquardt. The model (docs/model.md):
//
//   roll step i:     m_k,i = C_k Tx(φ_i) f_k + o_k
//   azimuth step j:  m_k,j = C_k Θᵀ Tz(ψ_j) Θ f_k + o_k,   Θ = Tx(τ_x) Ty(τ_y)
//
// with f_acc = [0, 0, g] (gravity in W, mg) and f_k the Earth's field at magnetometer k in W
// (nT, free: pointing error and gradient are absorbed). Unknowns: γ_k, δ_k, ε_k, o_k per triad,
// every step angle φ_i and ψ_j, g, every f_k, and the turntable tilt τ. Residuals are weighted
// by a noise σ per triad, estimated from the data unless given.
#pragma once

#include <atomic>

#include <functional>
#include <optional>
#include <utility>
#include <string_view>
#include <vector>

#include "hddcal/core/calibration.hpp"
#include "hddcal/core/recording.hpp"
#include "hddcal/procedure/coverage.hpp"

namespace hddcal {

/// Whether the ml fit also estimates each triad's scalar calibration (sensitivities and
/// non-orthogonality, the lower-triangular K of sensor_model.hpp).
enum class ScalarMode {
  Off,   ///< K = I: the readings are already scalar-calibrated (the paper's assumption)
  On,    ///< estimate K (needs readings over many orientations: static shots, roll groups)
  Auto,  ///< On when the recording has static shots, else Off
};

/// "on", "off", "auto".
const char* to_string(ScalarMode m);
/// The mode of a name written by to_string; unset for any other text.
std::optional<ScalarMode> scalar_mode_from_string(std::string_view text);

struct MlOptions {
  /// Noise σ per component (mg) of the accelerometer; 0 = estimate from the residuals.
  double acc_sigma_mg = 0.0;
  /// Noise σ per component (nT) of the magnetometers; 0 = estimate from the residuals.
  double mag_sigma_nT = 0.0;
  /// Estimate the tilt of the azimuth turntable's axis (2 parameters).
  bool estimate_tilt = true;
  /// Levenberg–Marquardt iterations at most, per pass.
  int max_iterations = 100;
  /// Polled by every solve (not owned; nullptr: none): when it turns true the calibration
  /// throws Interrupted within one solver iteration (a Ctrl-C on a long recording).
  const std::atomic<bool>* stop = nullptr;
  /// Reweighting passes when the noise is estimated (each re-solves from the last fit).
  int noise_passes = 2;
  /// Compute the covariance (sigma_deg) and check the rank of the Fisher information.
  bool compute_covariance = true;
  CoverageOptions coverage;
  /// Scalar calibration (see ScalarMode). On, static shots or several roll groups select the
  /// general model (roll groups at any pointing, static shots, docs/model.md).
  ScalarMode scalar = ScalarMode::Auto;
  /// Robust loss: Huber on the whitened residual norm |r|/σ of each step and triad, with this
  /// threshold (σ units); a step beyond it counts with weight threshold/|r|, and one beyond
  /// 10σ (a gross outlier) is then rejected (weight 1e-4) in one more solve. 0 = plain least
  /// squares. Steps beyond kOutlierSigma are flagged either way.
  double huber_sigma = 3.0;
  /// Gravity (mg) that fixes the accelerometer's scale when its K is estimated.
  double gravity_mg = kTypicalGravity_mg;
  /// Non-linear terms (core/nonlinearity.hpp) of the general model. By default
  /// leave-one-roll-group-out cross-validation chooses each triad's Legendre degree and
  /// cross-coupling (it needs two roll groups; docs/model.md); false keeps every triad linear.
  bool nonlinear_auto = true;
  /// Terms given instead (triad name → degree 1 … kMaxNonlinearDegree, 1 = none, and
  /// cross-coupling; triads not named are linear): for a study such as an out-of-sample check
  /// of a chosen model. Empty: as nonlinear_auto says.
  std::vector<std::pair<std::string, NonlinearShape>> nonlinear_shape;

  /// Throws ArgumentError naming the first option out of its range (σ ≥ 0, iterations ≥ 1,
  /// huber ≥ 0, gravity > 0, coverage limits). The estimators call it; so can a caller that
  /// wants the message before reading any data.
  void validate() const;
};

}  // namespace hddcal
