// The uncertainty of a coil fix: every input of locate_coil propagated into the position
// (first order), and the horizontal ellipse and quality a guidance engineer steers by.
#pragma once

#include <Eigen/Core>
#include <limits>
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
  /// Per triad a further covariance of the Earth-field reading (unit², correlated between its
  /// components: the thermal coefficients', compensate_temperature); empty: none.
  std::vector<Eigen::Matrix3d> earth_covariance;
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

/// A reason not to trust a fix.
enum class FixFlag : unsigned {
  LowSnr = 1u << 0,        ///< the coil field's SNR below FixAssessment::min_snr
  EarthFieldQc = 1u << 1,  ///< the epoch's Earth-field readings failed the survey checks
  Ambiguous = 1u << 2,     ///< r and −r fit equally well (FixQuality::Ambiguous)
  PoorFit = 1u << 3,       ///< residuals beyond TrackingOptions::poor_fit_sigma × the noise
  Uncalibrated = 1u << 4,  ///< located without a calibration (its σ that of an uncalibrated unit)
  /// the magnetometers' corrected Earth-field readings differ across the axis beyond what
  /// noise and a drill string's cross-axial field explain: the calibration is not this unit's
  MagnetometersDisagree = 1u << 5,
};
/// "low_snr", "earth_field_qc", "ambiguous", "poor_fit", "uncalibrated", "magnetometers_disagree".
const char* to_string(FixFlag f);

/// A set of FixFlag: the reasons not to trust one fix.
class FixFlags {
 public:
  void set(FixFlag f) { bits_ |= static_cast<unsigned>(f); }
  bool has(FixFlag f) const { return (bits_ & static_cast<unsigned>(f)) != 0; }
  bool empty() const { return bits_ == 0; }
  /// The flags set, in the order of FixFlag's values.
  std::vector<FixFlag> list() const;

 private:
  unsigned bits_ = 0;
};

/// How far a fix can be trusted, and the values behind it.
struct FixAssessment {
  FixFlags flags;  ///< the reasons, each a FixFlag
  /// The coil field's SNR (RMS over the magnetometers of |B_coil| / (σ √3)); NaN where the
  /// fix has no σ. Below min_snr (default 10: the field 10× its noise) the fix is LowSnr.
  double snr = std::numeric_limits<double>::quiet_NaN();
  double min_snr = 10.0;
  /// The Earth-field checks that failed (failed_checks), with their values and limits.
  std::string earth_field;
  /// Where the magnetometers disagree: their cross-axial difference and its limit (nT).
  double magnetometer_difference_nT = 0.0, magnetometer_limit_nT = 0.0;
  bool ok() const { return flags.empty(); }
  bool has(FixFlag f) const { return flags.has(f); }
  /// "ok", or every reason joined by ';' in the order of FixFlag (the `quality` column).
  std::string reasons() const;
  /// The values behind the reasons ("" when ok): "snr 4.2 < 10; |B| 812 nT from …".
  std::string detail() const;
};

/// The fix's assessment: its own quality (FixQuality), the SNR of `u` where given (null: no
/// σ, no SNR check), and the Earth-field checks of `earth` against `reference` where given
/// (null: no reference, passes).
FixAssessment assess_fix(const CoilFix& fix, const FixUncertainty* u, const SurveyStation* earth,
                         const SurveyOptions& reference, double min_snr = 10.0);

/// The cross-axial (y, z) difference between two magnetometers' corrected Earth-field readings
/// (H, nT) beyond which they cannot be one unit's: 5σ of the difference's noise, and the
/// cross-axial fields a drill string leaves (kMaxCrossAxialDifference_nT). A calibration of
/// another unit leaves thousands of nT (3° of 50 000 nT is 2 600 nT).
inline constexpr double kMaxCrossAxialDifference_nT = 150.0;
double magnetometer_difference_limit_nT(double mag_noise_nT);
/// Adds MagnetometersDisagree to `a` when the first two magnetometers' readings (`earth_H`,
/// housing frame, the triads' order) differ across the axis beyond the limit.
void check_magnetometers_agree(FixAssessment& a, const std::vector<Triad>& triads,
                               const std::vector<Eigen::Vector3d>& earth_H, double mag_noise_nT);

}  // namespace hddcal
