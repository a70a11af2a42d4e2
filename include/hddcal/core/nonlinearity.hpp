// The non-linearity of a triad's readings (docs/model.md "Non-linear terms"): real
// MEMS sensors are not linear at the 0.1 % level, and no rotation of the housing can hide that.
// hddcal models it as a correction of the offset-free reading v = m − o, before the linear model
// (K, C) applies, with x = v / s:
//
//   u_i = v_i + s Σ_{n=2}^{N} c_{i,n} P_n(x_i) + s e_i x_i x_{p(i)},   f_H = Cᵀ K⁻¹ u,
//
// with P_n the Legendre polynomials, s the triad's field scale (unit) and p(i) = (i + k) mod 3
// the axis that axis i cross-couples with (k = 1: x·y, y·z, z·x; k = 2: x·z, y·x, z·y; no
// cross-coupling: e = 0). A triad's readings over all orientations fill one axis uniformly on
// [−s, s] (Archimedes' hat-box theorem), and over that interval P_n (n ≥ 2) is orthogonal to 1
// and x: the terms do not trade with the offset or the sensitivity, and a linear sensor's
// coefficients scatter around 0.
//
// The cross-coupling term is the second-order cross-coupling of the accelerometer model equation
// of IEEE Std 1293-1998 (K_ip a_i a_p, K_io a_i a_o): a sensing element responds to the product
// of the field along its input axis and along one cross axis (its pendulum or output axis). Each
// axis gets one partner, and the partners follow the triad's cyclic order: a triad of like
// elements turned about its diagonal into the three axes has either arrangement, k = 1 or 2.
// By default cross-validation decides whether a triad has one, and only a triad with P2 is
// offered one (docs/model.md). The product of an axis with itself is P2's; the products of two
// cross axes (K_po, K_pp, K_oo) are left out: with the field's magnitude constant,
// x_j² + x_k² = 1 − x_i² trades them with P2.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

namespace hddcal {

/// Highest Legendre degree of the correction (P2 … P4).
constexpr int kMaxNonlinearDegree = 4;
/// Largest |c| of a non-linearity (a fraction of the field per term): 10 % is far beyond any
/// sensor this models (SAP6's MEMS: ~0.3 %); more is a fit the recording does not support or a
/// broken file, not a sensor. The reader refuses it, and so does calibrate.
constexpr double kMaxNonlinearCoefficient = 0.1;
/// Legendre coefficients per axis (degrees 2 … kMaxNonlinearDegree).
constexpr int kNonlinearTermsPerAxis = kMaxNonlinearDegree - 1;
/// A triad's coefficients: 3 × kNonlinearTermsPerAxis Legendre, then one cross-coupling per axis.
constexpr int kNonlinearTerms = 3 * kNonlinearTermsPerAxis + 3;

/// Which terms a triad's non-linearity has.
struct NonlinearShape {
  int degree = 1;  ///< highest Legendre degree, 1 … kMaxNonlinearDegree (1: none)
  int cross = 0;   ///< k of the cross-coupling partner p(i) = (i + k) mod 3: 0 none, 1 or 2
  bool linear() const { return degree < 2 && cross == 0; }
  friend bool operator==(const NonlinearShape&, const NonlinearShape&) = default;
};

/// "D", "D+xy" or "D+xz" (D the degree, +xy the partners x·y, y·z, z·x, +xz x·z, y·x, z·y);
/// ArgumentError naming what is wrong otherwise.
NonlinearShape parse_nonlinear_shape(const std::string& text);
/// The inverse of parse_nonlinear_shape.
std::string to_string(const NonlinearShape& shape);

/// The Legendre polynomial P_n(x), n ≥ 0, by Bonnet's recurrence
/// (n + 1) P_{n+1} = (2n + 1) x P_n − n P_{n−1}.
template <typename T>
T legendre(int n, const T& x) {
  if (n == 0) return T(1);
  T p0(1), p1 = x;
  for (int k = 1; k < n; ++k) {
    const T p2 = (T(2 * k + 1) * x * p1 - T(k) * p0) / T(k + 1);
    p0 = p1;
    p1 = p2;
  }
  return p1;
}

/// dP_n/dx, from (x² − 1) P_n' = n (x P_n − P_{n−1}) away from ±1 and P_n'(±1) = (±1)^{n+1} n(n+1)/2.
double legendre_derivative(int n, double x);

/// The index of coefficient c_{axis, degree} in a triad's kNonlinearTerms.
constexpr int nonlinear_index(int axis, int degree) { return axis * kNonlinearTermsPerAxis + degree - 2; }
/// The index of the cross-coupling coefficient e_axis in a triad's kNonlinearTerms.
constexpr int cross_index(int axis) { return 3 * kNonlinearTermsPerAxis + axis; }
/// The partner p(axis) of an axis under cross-coupling k (1 or 2).
constexpr int cross_partner(int axis, int k) { return (axis + k) % 3; }

/// A triad's Legendre coefficients as a table: rows the axes x, y, z, columns the degrees
/// 2 … max (nonlinear_index order is that table's row-major storage; the cross-coupling
/// coefficients follow it).
using NonlinearTable = Eigen::Matrix<double, 3, kNonlinearTermsPerAxis, Eigen::RowMajor>;
inline Eigen::Map<const NonlinearTable> nonlinear_table(const std::array<double, kNonlinearTerms>& c) {
  return Eigen::Map<const NonlinearTable>(c.data());
}

/// The linearised reading u of the offset-free reading v (unit), coefficients `c`
/// (kNonlinearTerms, nonlinear_index and cross_index order) of the terms `shape` has, field
/// scale `scale` (unit).
template <typename T>
Eigen::Matrix<T, 3, 1> linearised_reading(const Eigen::Matrix<T, 3, 1>& v, const T* c, const NonlinearShape& shape,
                                          double scale) {
  const Eigen::Matrix<T, 3, 1> x = v / scale;
  Eigen::Matrix<T, 3, 1> u = v;
  for (int i = 0; i < 3; ++i) {
    for (int n = 2; n <= shape.degree; ++n) u[i] += T(scale) * c[nonlinear_index(i, n)] * legendre(n, x[i]);
    if (shape.cross != 0) u[i] += T(scale) * c[cross_index(i)] * x[i] * x[cross_partner(i, shape.cross)];
  }
  return u;
}

/// A triad's fitted non-linearity.
struct AxisNonlinearity {
  NonlinearShape shape;  ///< the terms it has
  double scale = 1.0;    ///< s (unit): the field magnitude the readings are normalised by
  /// c_{i,n}, then e_i (dimensionless: fractions of s), nonlinear_index and cross_index order;
  /// 0 for a term `shape` does not have.
  std::array<double, kNonlinearTerms> coefficients{};
  /// Their 1σ (dimensionless), 0 where not estimated.
  std::array<double, kNonlinearTerms> sigma{};

  /// u = v + N(v) for the offset-free reading v (unit).
  Eigen::Vector3d linearise(const Eigen::Vector3d& v) const {
    return linearised_reading<double>(v, coefficients.data(), shape, scale);
  }
  /// s Σ c_{i,n} P_n(v_i / s): the Legendre part of one axis' correction at its offset-free
  /// reading v_i (unit), the part that is a function of that axis alone.
  double correction(int axis, double v) const;
  /// ∂u/∂v at the offset-free reading v (dimensionless): the local sensitivity matrix of the
  /// correction (identity for a linear triad).
  Eigen::Matrix3d jacobian(const Eigen::Vector3d& v) const;
};

}  // namespace hddcal
