// The closed-form start of a scalar calibration: the ellipsoid that readings of a constant
// field over many orientations lie on (the paper's first step, its refs. [3], [4]).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace hddcal {

/// Readings m of a field of constant magnitude r lie on the ellipsoid
/// (m − o)ᵀ M (m − o) = 1 with M = (K Kᵀ)⁻¹ / r², K the lower-triangular scalar matrix of
/// sensor_model.hpp (rotations cannot be seen in magnitudes).
struct EllipsoidFit {
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< o (unit of the readings)
  /// K Kᵀ = M⁻¹ / r², lower triangular with a positive diagonal, for the given r.
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  double rms = 0.0;  ///< RMS of |K⁻¹ (m − o)| − r over the readings (unit)
};

/// Algebraic least-squares fit of a general ellipsoid (9 coefficients) to `readings`, scaled
/// so that the field magnitude is `radius` (unit), or, with radius ≤ 0, so that K(0,0) = 1.
/// Throws ObservabilityError when the readings do not determine an ellipsoid (fewer than 9,
/// or all on a few planes, as in the paper's two turns).
EllipsoidFit fit_ellipsoid(const std::vector<Eigen::Vector3d>& readings, double radius);

/// Least-squares sphere (centre and radius, 4 coefficients): K = I·(r / radius), or K = I
/// with radius ≤ 0. Needs 4 readings not on one plane.
EllipsoidFit fit_sphere(const std::vector<Eigen::Vector3d>& readings, double radius);

}  // namespace hddcal
