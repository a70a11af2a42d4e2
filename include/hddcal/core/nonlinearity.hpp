// The per-axis non-linearity of a triad's readings (issue 14, docs/model.md "Non-linear
// terms"): real MEMS sensors are not linear at the 0.1 % level, and no rotation of the housing
// can hide that. hddcal models it as a correction of the offset-free reading v = m − o, axis
// by axis, before the linear model (K, C) applies:
//
//   u_i = v_i + s Σ_{n=2}^{N} c_{i,n} P_n(v_i / s),   f_H = Cᵀ K⁻¹ u,
//
// with P_n the Legendre polynomials and s the triad's field scale (unit). A triad's readings
// over all orientations fill one axis uniformly on [−s, s] (Archimedes' hat-box theorem), and
// over that interval P_n (n ≥ 2) is orthogonal to 1 and x: the terms do not trade with the
// offset or the sensitivity, and a linear sensor's coefficients scatter around 0.
#pragma once

#include <Eigen/Core>
#include <array>

namespace hddcal {

/// Highest Legendre degree of the correction (P2 … P4).
constexpr int kMaxNonlinearDegree = 4;
/// Coefficients per axis (degrees 2 … kMaxNonlinearDegree) and per triad.
constexpr int kNonlinearTermsPerAxis = kMaxNonlinearDegree - 1;
constexpr int kNonlinearTerms = 3 * kNonlinearTermsPerAxis;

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

/// A triad's coefficients as a table: rows the axes x, y, z, columns the degrees 2 … max
/// (nonlinear_index order is that table's row-major storage).
using NonlinearTable = Eigen::Matrix<double, 3, kNonlinearTermsPerAxis, Eigen::RowMajor>;
inline Eigen::Map<const NonlinearTable> nonlinear_table(const std::array<double, kNonlinearTerms>& c) {
  return Eigen::Map<const NonlinearTable>(c.data());
}

/// The linearised reading u of the offset-free reading v (unit), coefficients `c`
/// (kNonlinearTerms, nonlinear_index order) up to `degree` (≤ 1: none), field scale `scale`.
template <typename T>
Eigen::Matrix<T, 3, 1> linearised_reading(const Eigen::Matrix<T, 3, 1>& v, const T* c, int degree, double scale) {
  Eigen::Matrix<T, 3, 1> u = v;
  for (int i = 0; i < 3; ++i) {
    const T x = v[i] / scale;
    for (int n = 2; n <= degree; ++n) u[i] += T(scale) * c[nonlinear_index(i, n)] * legendre(n, x);
  }
  return u;
}

/// A triad's fitted non-linearity.
struct AxisNonlinearity {
  int degree = 1;      ///< highest Legendre degree used (2 … kMaxNonlinearDegree)
  double scale = 1.0;  ///< s (unit): the field magnitude the readings are normalised by
  /// c_{i,n} (dimensionless: a fraction of s), nonlinear_index order; 0 beyond `degree`.
  std::array<double, kNonlinearTerms> coefficients{};
  /// Their 1σ (dimensionless), 0 where not estimated.
  std::array<double, kNonlinearTerms> sigma{};

  /// u = v + N(v) for the offset-free reading v (unit).
  Eigen::Vector3d linearise(const Eigen::Vector3d& v) const {
    return linearised_reading<double>(v, coefficients.data(), degree, scale);
  }
  /// N_i(v_i) = u_i − v_i of one axis at the offset-free reading v_i (unit).
  double correction(int axis, double v) const;
  /// dN_i/dv_i of one axis at v_i (dimensionless): the local change of the axis' sensitivity.
  double slope(int axis, double v) const;
};

}  // namespace hddcal
