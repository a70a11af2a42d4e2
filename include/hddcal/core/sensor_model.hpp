// The sensor model of the calibration procedure (docs/model.md, conventions.md): the field a
// triad sees in the housing frame H at each step of a rotation, and the reading it gives.
// The estimators' residuals and the predictions of estimation/step_prediction.hpp evaluate these.
//
//   roll step:     f_H = Tx(φ) f_W
//   azimuth step:  f_H = Θᵀ Tz(ψ) Θ f_W,   Θ = Tx(τx) Ty(τy)  (turntable axis tilt)
//   reading:       m   = C_sensor_housing f_H + o,   C = Tz(γ) Ty(δ) Tx(ε)
//
// f_W is the reference field in the site frame W (gravity [0, 0, g] in mg, or the Earth's
// field at the magnetometer in nT); angles in radians.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "hddcal/core/recording.hpp"
#include "hddcal/core/rotation.hpp"

namespace hddcal {

/// f_H of a roll step at angle φ (rad).
template <typename T>
Vector3<T> roll_field_H(const T& phi, const Vector3<T>& f_W) {
  return Tx(phi) * f_W;
}

/// f_H of an azimuth step at angle ψ (rad) on a turntable tilted by Θ = Tx(τx) Ty(τy) (rad);
/// the housing is level in W at ψ = 0.
template <typename T>
Vector3<T> azimuth_field_H(const T& psi, const T& tilt_x, const T& tilt_y, const Vector3<T>& f_W) {
  const Matrix3<T> theta = Tx(tilt_x) * Ty(tilt_y);
  return theta.transpose() * (Tz(psi) * (theta * f_W));
}

/// The reading m = C(γ, δ, ε) f_H + o of a triad with misalignment angles [γ, δ, ε] (rad).
template <typename T>
Vector3<T> sensor_reading(const T* angles, const T* offset, const Vector3<T>& f_H) {
  return misalignment_matrix(angles[0], angles[1], angles[2]) * f_H + Vector3<T>(offset[0], offset[1], offset[2]);
}

/// The scalar calibration matrix of a triad from its 6 parameters: the lower-triangular
/// K = [k0 0 0; k1 k2 0; k3 k4 k5]. Row i is the sensitivity vector of sensor axis i in the
/// misaligned frame: its norm the axis' sensitivity, the angles between rows the axes'
/// non-orthogonality. The identity is a triad without scalar errors.
template <typename T>
Matrix3<T> scalar_matrix(const T* k) {
  const T z(0);
  Matrix3<T> m;
  m << k[0], z, z, k[1], k[2], z, k[3], k[4], k[5];
  return m;
}

/// The range of an axis' sensitivity (a diagonal element of K, relative to the nominal) that a
/// sensor can have: real triads lie within a few per cent of 1; an axis in µT among nT (×0.001)
/// or in G (×10⁵) is far outside. calibrate() refuses a result outside it.
constexpr double kMinSensitivity = 0.5, kMaxSensitivity = 2.0;

/// The reading with scalar errors: m = K C(γ, δ, ε) f_H + o (the general model).
template <typename T>
Vector3<T> sensor_reading(const T* K, const T* angles, const T* offset, const Vector3<T>& f_H) {
  return scalar_matrix(K) * (misalignment_matrix(angles[0], angles[1], angles[2]) * f_H) +
         Vector3<T>(offset[0], offset[1], offset[2]);
}

/// The turntable axis Θᵀ e_z, reported by its x and y components in W as angles (deg,
/// asin of the components), from the tilt parameters τ = [τx, τy] (rad).
Eigen::Vector2d turntable_axis_deg(const Eigen::Vector2d& tilt_rad);
/// The inverse: the tilt parameters τ (rad) of a reported axis (deg).
Eigen::Vector2d turntable_tilt_rad(const Eigen::Vector2d& axis_deg);

}  // namespace hddcal
