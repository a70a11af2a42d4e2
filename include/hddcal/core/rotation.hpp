// Elementary rotations and the orientation conventions of `docs/model.md` (and of the shared
// `conventions.md`). All rotations are *passive*: `Tz(a) * f_W` gives the coordinates of a
// fixed vector in a frame turned by `a` about z. Angles in radians. Templated on the scalar so
// that Ceres' automatic differentiation (ceres::Jet) runs through the same code.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace hddcal {

template <typename T>
using Matrix3 = Eigen::Matrix<T, 3, 3>;
template <typename T>
using Vector3 = Eigen::Matrix<T, 3, 1>;

/// Passive rotation about x by `a` (rad): rows [1 0 0; 0 c s; 0 -s c].
template <typename T>
Matrix3<T> Tx(const T& a) {
  using std::cos;
  using std::sin;
  const T c = cos(a), s = sin(a), z(0), o(1);
  Matrix3<T> m;
  m << o, z, z, z, c, s, z, -s, c;
  return m;
}

/// Passive rotation about y by `a` (rad): rows [c 0 -s; 0 1 0; s 0 c].
template <typename T>
Matrix3<T> Ty(const T& a) {
  using std::cos;
  using std::sin;
  const T c = cos(a), s = sin(a), z(0), o(1);
  Matrix3<T> m;
  m << c, z, -s, z, o, z, s, z, c;
  return m;
}

/// Passive rotation about z by `a` (rad): rows [c s 0; -s c 0; 0 0 1].
template <typename T>
Matrix3<T> Tz(const T& a) {
  using std::cos;
  using std::sin;
  const T c = cos(a), s = sin(a), z(0), o(1);
  Matrix3<T> m;
  m << c, s, z, -s, c, z, z, z, o;
  return m;
}

/// Misalignment of a triad relative to the housing: `C_sensor_housing = Tz(γ) Ty(δ) Tx(ε)`,
/// with γ the azimuth, δ the pitch and ε the roll misalignment (rad). A triad reads
/// `m = C_sensor_housing * f_H + o` (conventions.md, "Sensor model").
template <typename T>
Matrix3<T> misalignment_matrix(const T& azimuth, const T& pitch, const T& roll) {
  return Tz(azimuth) * Ty(pitch) * Tx(roll);
}

/// Orientation of the housing in the navigation frame N (North, East, Down), aerospace 3-2-1:
/// `f_H = C_housing_nav * f_N` with `C_housing_nav = Tx(R) Ty(P) Tz(A)`; A azimuth clockwise
/// from North, P pitch nose up, R roll right side down (rad).
template <typename T>
Matrix3<T> housing_from_nav(const T& azimuth, const T& pitch, const T& roll) {
  return Tx(roll) * Ty(pitch) * Tz(azimuth);
}

constexpr double kPi = 3.14159265358979323846;
constexpr double deg2rad(double deg) { return deg * kPi / 180.0; }
constexpr double rad2deg(double rad) { return rad * 180.0 / kPi; }

/// Wraps an angle (rad) into (-π, π].
inline double wrap_pi(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a <= -kPi ? a + 2.0 * kPi : a;
}

}  // namespace hddcal
