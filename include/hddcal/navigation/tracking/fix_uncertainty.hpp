// The uncertainty of a coil fix: every input of locate_coil propagated into the position
// (first order), and the horizontal ellipse and quality a guidance engineer steers by.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "hddcal/core/calibration.hpp"
#include "hddcal/core/recording.hpp"
#include "hddcal/navigation/tracking/tracking.hpp"

namespace hddcal {

/// The input uncertainties of one fix (1σ).
struct FixInputSigma {
  /// Per triad (the order of `triads`) the noise per component of the Earth-field (half-sum)
  /// reading: mg for the accelerometer, nT for magnetometers.
  std::vector<double> earth_noise;
  /// Noise per component of each coil-field (half-difference) reading (nT).
  double coil_noise_nT = 0.05;
  /// The full covariance of the stacked coil fields (3M × 3M, nT²), where known (a
  /// demodulated log: the magnetometers' errors are correlated); replaces coil_noise_nT.
  std::optional<Eigen::MatrixXd> coil_covariance;
  /// Relative σ of the coil's moment magnitude (0.01 = 1 %); 0 = exact.
  double moment_rel_sigma = 0.0;
  /// σ per component of each magnetometer's position in H (m); 0 = exact.
  double mag_position_sigma_m = 0.0;
  /// Include each triad's calibration covariance (misalignment angles and offset).
  bool calibration = true;
};

/// A fix's covariance and what follows from it.
struct FixUncertainty {
  Eigen::Matrix3d covariance_N = Eigen::Matrix3d::Zero();  ///< of [north, east, down] (m²)
  Eigen::Vector3d sigma_N = Eigen::Vector3d::Zero();       ///< 1σ north, east, down (m)
  /// The horizontal 95 % ellipse (χ²₂ = 5.991): semi-axes (m) and the major axis' azimuth
  /// (deg, clockwise from North, in [0, 180)).
  double ellipse_major_m = 0.0, ellipse_minor_m = 0.0, ellipse_azimuth_deg = 0.0;
  /// RMS over the magnetometers of |coil field| / (coil noise √3).
  double snr = 0.0;
};

/// Propagates into the fix `fix` of locate_coil (same arguments): the Earth-field readings'
/// noise (through the orientation), the coil readings' noise, the calibration's covariance,
/// the moment's and the magnetometer positions' σ. Each derivative is a central difference
/// of locate_coil itself, started at the fix. Throws SolverError when a perturbed fit fails.
FixUncertainty fix_uncertainty(const std::vector<Triad>& triads, const std::vector<Eigen::Vector3d>& earth,
                               const std::vector<Eigen::Vector3d>& coil, const Eigen::Vector3d& moment_N,
                               const Calibration* calibration, const TrackingOptions& options,
                               const FixInputSigma& sigma, const CoilFix& fix);

/// The fix's quality: "ok", or every reason not to trust it joined by ';' ("low_snr" below
/// `min_snr`, "ambiguous", "poor_fit", "earth_field_qc" when `earth_qc_passed` is false).
std::string fix_quality(const CoilFix& fix, const FixUncertainty& u, bool earth_qc_passed, double min_snr = 10.0);

}  // namespace hddcal
