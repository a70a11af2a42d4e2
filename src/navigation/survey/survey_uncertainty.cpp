#include "hddcal/navigation/survey/survey_uncertainty.hpp"

#include <fmt/format.h>

#include <cmath>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/navigation/survey/survey.hpp"
#include "hddcal/navigation/survey/interference.hpp"

namespace hddcal {
namespace {

/// Step of the central differences, as a fraction of each input's own σ scale.
constexpr double kStepOfSigma = 1e-3;

/// [azimuth, inclination, toolface] (rad) of a station.
Eigen::Vector3d survey_angles(const std::vector<Triad>& triads, const std::vector<Eigen::Vector3d>& readings,
                              const Calibration* cal, const SurveyOptions& options = {}) {
  const Orientation o = survey_station(triads, readings, cal, options).orientation;
  return {o.azimuth, kPi / 2 - o.pitch, o.roll};
}

/// The difference of two angle triples, each wrapped into (−π, π].
Eigen::Vector3d angle_difference(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return {wrap_pi(a[0] - b[0]), wrap_pi(a[1] - b[1]), wrap_pi(a[2] - b[2])};
}

}  // namespace

std::vector<double> survey_noise(const std::vector<Triad>& triads, const Calibration* cal, double acc_sigma_mg,
                                 double mag_sigma_nT) {
  std::vector<double> out;
  for (const auto& t : triads) {
    const double given = t.kind == TriadKind::Accelerometer ? acc_sigma_mg : mag_sigma_nT;
    double sigma = given;
    if (!(sigma > 0) && cal)
      if (const TriadCalibration* c = cal->find(t.name)) sigma = c->noise_sigma;
    if (!(sigma > 0) || !std::isfinite(sigma))
      throw ArgumentError(fmt::format("survey: no noise σ for {} (give it, or a calibration that estimated it)", t.name));
    out.push_back(sigma);
  }
  return out;
}

namespace {

/// The interference estimate's share: J Σ_θ Jᵀ, J the derivative of the angles by θ (central
/// differences of the corrected survey along each column of θ).
Eigen::Matrix3d interference_covariance(const std::vector<Triad>& triads, const std::vector<Eigen::Vector3d>& readings,
                                        const Calibration* cal, const InterferenceEstimate& e) {
  const Eigen::Index n = e.theta.size();
  Eigen::MatrixXd J(3, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double h = kStepOfSigma * std::max(std::sqrt(std::max(e.covariance(j, j), 0.0)), 1e-3);
    SurveyOptions plus, minus;
    for (std::size_t k = 0; k < triads.size(); ++k) {
      const Eigen::Vector3d d = e.field_map[k].col(j) * h;
      plus.interference_H.push_back(e.field_at(k) + d);
      minus.interference_H.push_back(e.field_at(k) - d);
    }
    J.col(j) = angle_difference(survey_angles(triads, readings, cal, plus), survey_angles(triads, readings, cal, minus)) /
               (2 * h);
  }
  return J * e.covariance * J.transpose();
}

}  // namespace

SurveySigma survey_sigma(const std::vector<Triad>& triads, const std::vector<Eigen::Vector3d>& readings,
                         const Calibration* cal, const std::vector<double>& noise,
                         const InterferenceEstimate* interference,
                         const std::vector<Eigen::Matrix3d>* reading_covariance) {
  if (noise.size() != triads.size() || readings.size() != triads.size() ||
      (reading_covariance && reading_covariance->size() != triads.size()))
    throw ArgumentError("survey_sigma: one reading and one noise σ per triad are needed");
  const bool corrected = interference && !interference->empty();
  if (corrected && interference->field_map.size() != triads.size())
    throw ArgumentError("survey_sigma: the interference estimate is of other triads");
  SurveyOptions options;
  if (corrected) options.interference_H = interference->correction();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  // The readings' noise and further covariance: Σ_k J_k (σ_k² I + Σ_k) J_kᵀ, J_k the derivative
  // by triad k's reading.
  for (std::size_t k = 0; k < triads.size(); ++k) {
    const double h = kStepOfSigma * noise[k];
    Eigen::Matrix3d J;
    for (int a = 0; a < 3; ++a) {
      std::vector<Eigen::Vector3d> plus = readings, minus = readings;
      plus[k][a] += h, minus[k][a] -= h;
      J.col(a) =
          angle_difference(survey_angles(triads, plus, cal, options), survey_angles(triads, minus, cal, options)) /
          (2 * h);
    }
    Eigen::Matrix3d S = noise[k] * noise[k] * Eigen::Matrix3d::Identity();
    if (reading_covariance) S += (*reading_covariance)[k];
    cov += J * S * J.transpose();
  }
  // The calibration's uncertainty: per triad J_c C_k J_cᵀ over [γ, δ, ε, o].
  if (cal)
    for (std::size_t k = 0; k < triads.size(); ++k) {
      const TriadCalibration* t = cal->find(triads[k].name);
      if (!t || !t->covariance) continue;
      const Eigen::Matrix<double, 6, 6>& C = *t->covariance;
      Eigen::Matrix<double, 3, 6> J;
      for (int p = 0; p < 6; ++p) {
        const double h = kStepOfSigma * std::max(std::sqrt(std::max(C(p, p), 0.0)), p < 3 ? 1e-9 : 1e-6);
        Calibration plus = *cal, minus = *cal;
        auto& tp = plus.triads[static_cast<std::size_t>(t - cal->triads.data())];
        auto& tm = minus.triads[static_cast<std::size_t>(t - cal->triads.data())];
        if (p < 3) tp.angles_rad[p] += h, tm.angles_rad[p] -= h;
        else tp.offset[p - 3] += h, tm.offset[p - 3] -= h;
        J.col(p) = angle_difference(survey_angles(triads, readings, &plus, options),
                                    survey_angles(triads, readings, &minus, options)) /
                   (2 * h);
      }
      cov += J * C * J.transpose();
    }
  if (corrected) cov += interference_covariance(triads, readings, cal, *interference);
  SurveySigma s;
  s.covariance = cov;
  s.azimuth = std::sqrt(std::max(cov(0, 0), 0.0));
  s.inclination = std::sqrt(std::max(cov(1, 1), 0.0));
  s.toolface = std::sqrt(std::max(cov(2, 2), 0.0));
  return s;
}

}  // namespace hddcal
