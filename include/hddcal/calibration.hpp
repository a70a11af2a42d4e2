// The result of a misalignment calibration: per triad the misalignment C_sensor_housing and
// the offset o of the sensor model `m = C_sensor_housing f_H + o` (conventions.md), with their
// covariance and the diagnostics of the fit.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "hddcal/recording.hpp"

namespace hddcal {

/// A step whose whitened residual norm |r|/σ exceeds this is flagged as an outlier (σ units).
/// For three Gaussian components |r|/σ > 5 has probability 1e-5 per step and triad.
constexpr double kOutlierSigma = 5.0;

/// Calibration of one triad.
struct TriadCalibration {
  Triad triad;
  /// Misalignment angles (rad): [γ azimuth, δ pitch, ε roll], C = Tz(γ) Ty(δ) Tx(ε).
  Eigen::Vector3d angles_rad = Eigen::Vector3d::Zero();
  /// Offset o in the triad's unit (mg or nT), sensor frame.
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  /// Covariance of [γ, δ, ε (rad), o (unit)]; zero when not computed.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  /// RMS of the fit residuals of this triad (unit), over all its components.
  double residual_rms = 0.0;
  /// Noise standard deviation per component used to weight this triad (unit).
  double noise_sigma = 0.0;
  /// Reference field estimated at this triad in the site frame W (unit): gravity [0,0,g] for
  /// the accelerometer, the Earth's field for a magnetometer. Not estimated by every method.
  std::optional<Eigen::Vector3d> field_W;

  /// C_sensor_housing: maps housing coordinates to sensor coordinates.
  Eigen::Matrix3d C_sensor_housing() const;
  /// The corrected reading in the housing frame: f_H = C_sensorᵀ (m − o).
  Eigen::Vector3d to_housing(const Eigen::Vector3d& m) const;
  /// One standard deviation of γ, δ, ε (rad), from the covariance.
  Eigen::Vector3d sigma_rad() const;
};

/// A quality flag of a calibration: a short code and a sentence.
struct QualityFlag {
  std::string code;     ///< e.g. "large_residual", "nominal_angle_mismatch"
  std::string message;  ///< one sentence for a person
};

/// A complete calibration of a unit.
struct Calibration {
  std::string method;  ///< "ml" or "paper"
  std::vector<TriadCalibration> triads;
  /// Fitted step angles (deg), parallel to the recording's steps_of(Roll) / steps_of(Azimuth);
  /// empty for methods that do not fit them.
  std::vector<double> roll_angles_deg, azimuth_angles_deg;
  /// Tilt of the azimuth turntable's axis from the vertical, where estimated: the axis' x and
  /// y components in W, as angles (deg; asin of the unit vector's components).
  std::optional<Eigen::Vector2d> tilt_deg;
  std::vector<QualityFlag> flags;
  // Solver diagnostics.
  int iterations = 0;
  double final_cost = 0.0;
  std::size_t num_residuals = 0, num_parameters = 0;

  /// The triad of this name; throws ArgumentError if absent.
  const TriadCalibration& triad(const std::string& name) const;
  const TriadCalibration* find(const std::string& name) const;
};

}  // namespace hddcal
