#include "hddcal/core/nonlinearity.hpp"

#include <cmath>

namespace hddcal {

double legendre_derivative(int n, double x) {
  if (n == 0) return 0.0;
  if (std::abs(std::abs(x) - 1.0) < 1e-12) return (x > 0 || n % 2 == 1 ? 1.0 : -1.0) * n * (n + 1) / 2.0;
  return n * (x * legendre(n, x) - legendre(n - 1, x)) / (x * x - 1.0);
}

double AxisNonlinearity::correction(int axis, double v) const {
  double n_v = 0.0;
  for (int n = 2; n <= degree; ++n) n_v += scale * coefficients[static_cast<std::size_t>(nonlinear_index(axis, n))] * legendre(n, v / scale);
  return n_v;
}

double AxisNonlinearity::slope(int axis, double v) const {
  double d = 0.0;
  for (int n = 2; n <= degree; ++n)
    d += coefficients[static_cast<std::size_t>(nonlinear_index(axis, n))] * legendre_derivative(n, v / scale);
  return d;
}

}  // namespace hddcal
