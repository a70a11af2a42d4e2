// The magnetic tracker: the position of an excitation coil (a magnetic dipole) relative to the
// unit's reference point, in N, from the coil's field at the unit's magnetometers.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "hddcal/core/calibration.hpp"
#include "hddcal/navigation/survey/survey.hpp"

namespace hddcal {

/// The field (nT) of a dipole of moment `moment` (A·m²) at offset `r` (m) from it:
/// B = 100 (3 (m·r̂) r̂ − m) / |r|³  (μ0/4π = 100 nT·m/A).
Eigen::Vector3d dipole_field(const Eigen::Vector3d& moment, const Eigen::Vector3d& r);

struct TrackingOptions {
  /// Magnetometer positions in H (m), in magnetometer order; default mag1 at +0.5 m,
  /// mag2 at −0.5 m on the axis (conventions.md).
  std::vector<Eigen::Vector3d> mag_positions_H{{0.5, 0.0, 0.0}, {-0.5, 0.0, 0.0}};
  /// A first guess of the coil's position (N, m); without it the fit starts from the
  /// closed-form dipole inversion and tries both r and −r.
  std::optional<Eigen::Vector3d> initial_N;
  /// Noise of the coil field per component (nT): weights the fit and decides when r and −r
  /// cannot be told apart.
  double coil_noise_nT = 0.05;
  /// The full covariance of the stacked raw coil readings (3M × 3M, nT², in the order of the
  /// magnetometers, each in its sensor frame), where known (a demodulated log: the
  /// magnetometers share the interference); replaces coil_noise_nT. The fit is then weighted
  /// by its inverse, carried into N through each triad's correction and the orientation.
  std::optional<Eigen::MatrixXd> coil_covariance;
  /// Levenberg–Marquardt iterations at most per start.
  int max_iterations = 50;
  /// Another solution this far from the best (as a fraction of the range) is a mirror of it.
  double mirror_separation = 0.5;
  /// r and −r are not told apart when their χ² differ by less than this (9: 3σ).
  double ambiguity_chi2 = 9.0;
  /// A fit whose RMS residual exceeds this many coil_noise_nT is a poor fit.
  double poor_fit_sigma = 5.0;
  /// The drill string's interference per triad (nT, housing frame, the triads' order; empty:
  /// none), subtracted from the calibrated Earth-field readings before the orientation is
  /// found, as the survey of the same run subtracted it (a run's estimate,
  /// InterferenceEstimate::correction); the coil field, a half-difference, carries none.
  std::vector<Eigen::Vector3d> interference_H;
  /// Throws ArgumentError for magnetometer positions or a first guess that are not finite or
  /// lie beyond 100 m (positions) or 1 km (the guess), a noise that is not > 0, fewer than
  /// one iteration, thresholds that are not finite and > 0.
  void validate() const;
};

/// How far a fix can be trusted.
enum class FixQuality {
  Ok,         ///< one solution, residuals within the noise
  Ambiguous,  ///< r and −r fit equally well within the noise
  PoorFit,    ///< residuals beyond poor_fit_sigma × the noise
};
/// "ok", "ambiguous", "poor_fit".
const char* to_string(FixQuality q);

/// One located coil.
struct CoilFix {
  Eigen::Vector3d position_N = Eigen::Vector3d::Zero();  ///< coil relative to the reference point (m)
  double range_m = 0.0;
  double residual_nT = 0.0;       ///< RMS of the dipole fit residuals
  double chi2 = 0.0;              ///< the fit's weighted sum of squared residuals (σ units)
  Orientation unit;               ///< the unit's orientation used
  bool ambiguous = false;         ///< r and −r fit equally well within the noise
  FixQuality quality = FixQuality::Ok;
};

/// Locates the coil for one epoch. `earth` are the raw half-sum readings (acc first, then the
/// magnetometers, in the order of `triads`), `coil` the raw half-difference readings of each
/// magnetometer (nT), one per magnetometer and one position each in `options` (any number,
/// at least one); `moment_N` the coil's moment (A·m², in N). The fit minimises the residuals
/// whitened by the coil noise (or its full covariance). Throws ArgumentError when the counts
/// disagree or the covariance is not positive definite, SolverError when no start converges.
CoilFix locate_coil(const std::vector<Triad>& triads, const std::vector<Eigen::Vector3d>& earth,
                    const std::vector<Eigen::Vector3d>& coil, const Eigen::Vector3d& moment_N,
                    const Calibration* calibration, const TrackingOptions& options = {});

}  // namespace hddcal
