// The uncertainty of a surveyed orientation: the readings' noise and the calibration's own
// covariance propagated into azimuth, inclination and toolface (first order).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "hddcal/core/calibration.hpp"
#include "hddcal/core/recording.hpp"

namespace hddcal {

struct InterferenceEstimate;

/// 1σ of a station's angles (rad).
struct SurveySigma {
  double azimuth = 0.0;      ///< magnetic azimuth, from the mean magnetometer
  double inclination = 0.0;  ///< from the vertical (90° − pitch)
  double toolface = 0.0;     ///< gravity toolface: the roll of conventions.md
  /// Covariance of [azimuth, inclination, toolface] (rad²).
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
};

/// Propagates into the angles of survey_station:
///   - the noise of each reading: σ per component per triad (`noise`, mg or nT, in the order
///     of `triads`), independent between components and triads;
///   - where `calibration` has a covariance, each triad's 6 × 6 covariance of its misalignment
///     angles and offset (independent between triads; the scalar K is taken as exact).
/// The derivatives are central differences of survey_station itself (steps of 10⁻⁴ σ scale),
/// so the propagation follows exactly the orientation the survey reports. Without a
/// calibration the raw readings are the housing frame and only the noise counts.
///   - where `interference` is a run's estimate (not empty), its covariance Σ_θ (J Σ_θ Jᵀ, J the
///     derivative by θ); the angles are then those of the readings corrected by it;
///   - where `reading_covariance` is given (per triad, unit²), a further covariance of each
///     reading, J_k Σ_k J_kᵀ: the thermal coefficients' (compensate_temperature).
SurveySigma survey_sigma(const std::vector<Triad>& triads, const std::vector<Eigen::Vector3d>& readings,
                         const Calibration* calibration, const std::vector<double>& noise,
                         const InterferenceEstimate* interference = nullptr,
                         const std::vector<Eigen::Matrix3d>* reading_covariance = nullptr);

/// The noise σ per triad a calibration estimated (its noise_sigma), for survey_sigma;
/// `acc_sigma_mg` / `mag_sigma_nT` > 0 override it. Throws ArgumentError when neither gives one.
std::vector<double> survey_noise(const std::vector<Triad>& triads, const Calibration* calibration,
                                 double acc_sigma_mg = 0.0, double mag_sigma_nT = 0.0);

}  // namespace hddcal
