#include "hddcal/core/thermal.hpp"

#include <cmath>

#include "hddcal/core/errors.hpp"

namespace hddcal {
namespace {

/// Σ_{n=1}^{N} c_{i,n} ΔTⁿ per axis.
Eigen::Vector3d polynomial(const Eigen::Matrix3d& c, int degree, double dT) {
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  double p = 1.0;
  for (int n = 1; n <= degree; ++n) {
    p *= dT;
    out += c.col(n - 1) * p;
  }
  return out;
}

void check_degrees(const TriadThermal& t) {
  for (int d : {t.offset_degree, t.sensitivity_degree})
    if (d < 0 || d > kMaxThermalDegree)
      throw ArgumentError("thermal: a polynomial's degree must be 0 … " + std::to_string(kMaxThermalDegree));
}

}  // namespace

const char* to_string(ThermalStatus s) {
  switch (s) {
    case ThermalStatus::None: return "";
    case ThermalStatus::Compensated: return "compensated";
    case ThermalStatus::NoTemperature: return "no_temperature";
    case ThermalStatus::OutsideRange: return "outside_range";
    case ThermalStatus::Uncompensated: return "uncompensated";
  }
  return "";
}

Eigen::Vector3d TriadThermal::offset_drift(double dT) const {
  check_degrees(*this);
  return polynomial(offset_coefficients, offset_degree, dT);
}

Eigen::Vector3d TriadThermal::sensitivity_factor(double dT) const {
  check_degrees(*this);
  return Eigen::Vector3d::Ones() + polynomial(sensitivity_coefficients, sensitivity_degree, dT);
}

Eigen::VectorXd TriadThermal::parameters() const {
  check_degrees(*this);
  Eigen::VectorXd p(parameter_count());
  Eigen::Index j = 0;
  for (int i = 0; i < 3; ++i)
    for (int n = 1; n <= offset_degree; ++n) p[j++] = offset_coefficients(i, n - 1);
  for (int i = 0; i < 3; ++i)
    for (int n = 1; n <= sensitivity_degree; ++n) p[j++] = sensitivity_coefficients(i, n - 1);
  return p;
}

void TriadThermal::set_parameters(const Eigen::VectorXd& p) {
  check_degrees(*this);
  if (p.size() != parameter_count()) throw ArgumentError("thermal: wrong number of coefficients");
  offset_coefficients.setZero();
  sensitivity_coefficients.setZero();
  Eigen::Index j = 0;
  for (int i = 0; i < 3; ++i)
    for (int n = 1; n <= offset_degree; ++n) offset_coefficients(i, n - 1) = p[j++];
  for (int i = 0; i < 3; ++i)
    for (int n = 1; n <= sensitivity_degree; ++n) sensitivity_coefficients(i, n - 1) = p[j++];
}

Eigen::Vector3d TriadThermal::to_reference(const Eigen::Vector3d& m, const Eigen::Vector3d& offset, double dT) const {
  return offset + (m - offset - offset_drift(dT)).cwiseQuotient(sensitivity_factor(dT));
}

Eigen::MatrixXd TriadThermal::reading_jacobian(const Eigen::Vector3d& m, const Eigen::Vector3d& offset,
                                               double dT) const {
  // m_ref,i = o_i + (m_i − o_i − w_i) / k_i: ∂/∂ω_{i,n} = −ΔTⁿ / k_i, ∂/∂κ_{i,n} = −(m_ref,i − o_i) ΔTⁿ / k_i.
  const Eigen::Vector3d k = sensitivity_factor(dT);
  const Eigen::Vector3d u = (m - offset - offset_drift(dT)).cwiseQuotient(k);
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(3, parameter_count());
  Eigen::Index j = 0;
  for (int i = 0; i < 3; ++i)
    for (int n = 1; n <= offset_degree; ++n) G(i, j++) = -std::pow(dT, n) / k[i];
  for (int i = 0; i < 3; ++i)
    for (int n = 1; n <= sensitivity_degree; ++n) G(i, j++) = -u[i] * std::pow(dT, n) / k[i];
  return G;
}

}  // namespace hddcal
