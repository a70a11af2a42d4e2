// Elementary rotations and the orientation conventions of `docs/model.md` (and of the shared
// `conventions.md`). All rotations are *passive*: `Tz(a) * f_W` gives the coordinates of a
// fixed vector in a frame turned by `a` about z. Angles in radians. Templated on the scalar so
// that Ceres' automatic differentiation (ceres::Jet) runs through the same code.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>

namespace hddcal {

template <typename T>
using Matrix3 = Eigen::Matrix<T, 3, 3>;
template <typename T>
using Vector3 = Eigen::Matrix<T, 3, 1>;

/// The pattern of a passive rotation about axis `Axis` (0 = x, 1 = y, 2 = z) with `c`, `s` in
/// the plane of the other two axes (i, j in cyclic order) and `on_axis` on it:
/// m(Axis, Axis) = on_axis, m(i, i) = m(j, j) = c, m(i, j) = s, m(j, i) = −s.
template <int Axis, typename T>
Matrix3<T> about_axis(const T& c, const T& s, const T& on_axis) {
  constexpr int i = (Axis + 1) % 3, j = (Axis + 2) % 3;
  Matrix3<T> m;
  m.setConstant(T(0));
  m(Axis, Axis) = on_axis;
  m(i, i) = c;
  m(j, j) = c;
  m(i, j) = s;
  m(j, i) = -s;
  return m;
}

/// Passive rotation about axis `Axis` by `a` (rad), and its derivative with respect to `a`
/// (per rad): dT(a)/da = −[e_Axis]× T(a), the pattern with (c, s, 1) → (−s, c, 0).
template <int Axis, typename T>
Matrix3<T> rotation_about(const T& a) {
  using std::cos;
  using std::sin;
  return about_axis<Axis>(T(cos(a)), T(sin(a)), T(1));
}
template <int Axis, typename T>
Matrix3<T> rotation_derivative_about(const T& a) {
  using std::cos;
  using std::sin;
  return about_axis<Axis>(T(-sin(a)), T(cos(a)), T(0));
}

/// Passive rotation about x by `a` (rad): rows [1 0 0; 0 c s; 0 -s c].
template <typename T>
Matrix3<T> Tx(const T& a) { return rotation_about<0>(a); }
/// Passive rotation about y by `a` (rad): rows [c 0 -s; 0 1 0; s 0 c].
template <typename T>
Matrix3<T> Ty(const T& a) { return rotation_about<1>(a); }
/// Passive rotation about z by `a` (rad): rows [c s 0; -s c 0; 0 0 1].
template <typename T>
Matrix3<T> Tz(const T& a) { return rotation_about<2>(a); }

/// dTx/da (per rad): rows [0 0 0; 0 −s c; 0 −c −s].
template <typename T>
Matrix3<T> dTx(const T& a) { return rotation_derivative_about<0>(a); }
/// dTy/da (per rad): rows [−s 0 −c; 0 0 0; c 0 −s].
template <typename T>
Matrix3<T> dTy(const T& a) { return rotation_derivative_about<1>(a); }
/// dTz/da (per rad): rows [−s c 0; −c −s 0; 0 0 0].
template <typename T>
Matrix3<T> dTz(const T& a) { return rotation_derivative_about<2>(a); }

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

/// The names of a frame's axes 0, 1, 2.
inline constexpr std::array<const char*, 3> kAxisNames{"x", "y", "z"};

constexpr double kPi = 3.14159265358979323846;
/// One degree in rad (x_deg · kDeg is deg2rad(x_deg) to the last bit but one: the simulators'
/// constant).
constexpr double kDeg = kPi / 180.0;
constexpr double deg2rad(double deg) { return deg * kPi / 180.0; }
constexpr double rad2deg(double rad) { return rad * 180.0 / kPi; }

/// Wraps an angle (rad) into (-π, π].
inline double wrap_pi(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a <= -kPi ? a + 2.0 * kPi : a;
}

/// Wraps an angle (rad) into [0, 2π): an azimuth.
inline double wrap_2pi(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a < 0 ? a + 2.0 * kPi : a;
}

}  // namespace hddcal
