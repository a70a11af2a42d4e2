#include "hddcal/core/nonlinearity.hpp"

#include <cmath>

#include "hddcal/core/errors.hpp"

namespace hddcal {

double legendre_derivative(int n, double x) {
  if (n == 0) return 0.0;
  if (std::abs(std::abs(x) - 1.0) < 1e-12) return (x > 0 || n % 2 == 1 ? 1.0 : -1.0) * n * (n + 1) / 2.0;
  return n * (x * legendre(n, x) - legendre(n - 1, x)) / (x * x - 1.0);
}

namespace {
constexpr const char* kCrossSuffix[] = {"", "+xy", "+xz"};
}  // namespace

NonlinearShape parse_nonlinear_shape(const std::string& text) {
  NonlinearShape shape;
  const bool digit = !text.empty() && text[0] >= '1' && text[0] <= '9';
  if (digit) {
    shape.degree = text[0] - '0';
    const std::string rest = text.substr(1);
    for (int k = 0; k < 3; ++k)
      if (rest == kCrossSuffix[k]) {
        shape.cross = k;
        if (shape.degree <= kMaxNonlinearDegree) return shape;
      }
  }
  throw ArgumentError("'" + text.substr(0, 20) + "' is not a non-linearity: D, D+xy or D+xz with D from 1 to " +
                      std::to_string(kMaxNonlinearDegree));
}

std::string to_string(const NonlinearShape& shape) {
  return std::to_string(shape.degree) + kCrossSuffix[shape.cross];
}

double AxisNonlinearity::correction(int axis, double v) const {
  double n_v = 0.0;
  for (int n = 2; n <= shape.degree; ++n)
    n_v += scale * coefficients[static_cast<std::size_t>(nonlinear_index(axis, n))] * legendre(n, v / scale);
  return n_v;
}

Eigen::Matrix3d AxisNonlinearity::jacobian(const Eigen::Vector3d& v) const {
  const Eigen::Vector3d x = v / scale;
  Eigen::Matrix3d J = Eigen::Matrix3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int n = 2; n <= shape.degree; ++n)
      J(i, i) += coefficients[static_cast<std::size_t>(nonlinear_index(i, n))] * legendre_derivative(n, x[i]);
    if (shape.cross != 0) {
      // ∂(s e x_i x_p)/∂v_i = e x_p, ∂/∂v_p = e x_i
      const int p = cross_partner(i, shape.cross);
      const double e = coefficients[static_cast<std::size_t>(cross_index(i))];
      J(i, i) += e * x[p];
      J(i, p) += e * x[i];
    }
  }
  return J;
}

}  // namespace hddcal
