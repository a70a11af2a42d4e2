// Private to navigation/survey: the interference estimate's least-squares problem (its residual
// functors, each with its equation, and the run as a FitProblem of the robust-fit driver). The
// estimate's assembly from the solved problem (terms, σ, reasons, station fits) is in
// interference.cpp.
#pragma once

#include <ceres/ceres.h>
#include <ceres/normal_prior.h>

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "estimation/robust_fit.hpp"
#include "estimation/solver.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/navigation/survey/interference.hpp"
#include "hddcal/navigation/survey/survey.hpp"

namespace hddcal::detail {

/// A magnetometer of the fit: one of the unit's, or (mode Msa) their mean.
struct FitMagnetometer {
  std::string name;
  std::vector<Eigen::Vector3d> readings;  ///< per station, H (nT)
  Eigen::VectorXd axial;                  ///< field per unit axial term, per term of its block
  std::size_t axial_block = 0;            ///< its axial block
};

/// g = C_H_N(A, P, R) [0, 0, G]: r = (g − g_H) / σ (mg).
struct GravityResidual {
  Eigen::Vector3d g_H;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* o, const T* G, T* r) const {
    const Matrix3<T> C = housing_from_nav(o[0], o[1], o[2]);
    for (int i = 0; i < 3; ++i) r[i] = (C(i, 2) * G[0] - T(g_H[i])) * inv_sigma;
    return true;
  }
};

/// b = C_H_N(A, P, R) [F cos I, 0, F sin I] + [aᵀp, c_y, c_z]: r = (b − b_H) / σ (nT).
template <int P>
struct FieldResidual {
  Eigen::Vector3d b_H;
  Eigen::Matrix<double, P, 1> a;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* o, const T* FI, const T* p, const T* c, T* r) const {
    const Matrix3<T> C = housing_from_nav(o[0], o[1], o[2]);
    const T h = FI[0] * cos(FI[1]), v = FI[0] * sin(FI[1]);
    T axial = T(0);
    for (int j = 0; j < P; ++j) axial += T(a[j]) * p[j];
    const T d[3] = {axial, c[0], c[1]};
    for (int i = 0; i < 3; ++i) r[i] = (C(i, 0) * h + C(i, 2) * v + d[i] - T(b_H[i])) * inv_sigma;
    return true;
  }
};

/// The run as a FitProblem of the robust-fit driver: a "step" is a station, its "triads" the
/// accelerometer and the fit's magnetometers.
class InterferenceProblem : public detail::FitProblem {
 public:
  InterferenceProblem(std::vector<Eigen::Vector3d> gravity, std::vector<FitMagnetometer> mags,
                      std::vector<int> block_sizes, const std::optional<ReferencePrior>& reference,
                      std::vector<double> axial_prior, double cross_prior)
      : g_(std::move(gravity)), mags_(std::move(mags)), reference_(reference), axial_prior_(std::move(axial_prior)),
        cross_prior_(cross_prior) {
    for (int s : block_sizes) axial_.emplace_back(static_cast<std::size_t>(s), 0.0);
    cross_.assign(mags_.size(), {0.0, 0.0});
    start();
  }

  void build(const std::vector<double>& sigma, const detail::LossSettings& loss) override {
    problem_ = detail::new_problem(std::move(problem_));
    sigma_ = sigma;
    residuals_ = 0;
    for (std::size_t i = 0; i < g_.size(); ++i) {
      if (omit_rejected_ && rejected(loss, i)) continue;
      add(new ceres::AutoDiffCostFunction<GravityResidual, 3, 3, 1>(new GravityResidual{g_[i], 1.0 / sigma[0]}),
          detail::block_loss(loss, i, 0), {orientation_[i].data(), &gravity_});
      for (std::size_t m = 0; m < mags_.size(); ++m) {
        const FitMagnetometer& k = mags_[m];
        double* p = axial_[k.axial_block].data();
        ceres::CostFunction* cost = nullptr;
        if (k.axial.size() == 1)
          cost = new ceres::AutoDiffCostFunction<FieldResidual<1>, 3, 3, 2, 1, 2>(
              new FieldResidual<1>{k.readings[i], k.axial, 1.0 / sigma[m + 1]});
        else
          cost = new ceres::AutoDiffCostFunction<FieldResidual<2>, 3, 3, 2, 2, 2>(
              new FieldResidual<2>{k.readings[i], k.axial, 1.0 / sigma[m + 1]});
        add(cost, detail::block_loss(loss, i, m + 1), {orientation_[i].data(), field_.data(), p, cross_[m].data()});
      }
    }
    add_priors();
  }

  /// The driver's Final solve ends here as its Intermediate one does (an accepted step lowering
  /// ½χ² by ≤ 10⁻²): the run's problem is nearly linear and its terms' σ are what matter; at
  /// 10 000 stations the strict end took 29 iterations instead of 10, and over the Monte Carlo of
  /// tests/navigation/survey/test_interference.cpp the azimuths' RMS and coverage agree to 4 digits.
  ceres::Solver::Summary solve(int max_iterations, detail::SolveStage stage) override {
    std::vector<double*> eliminate;
    for (auto& o : orientation_) eliminate.push_back(o.data());
    return detail::solve_schur(*problem_, eliminate, max_iterations,
                               stage == detail::SolveStage::Final ? detail::SolveStage::Intermediate : stage, stop);
  }

  detail::StepNorms step_residual_norms() override {
    detail::StepNorms out(g_.size(), std::vector<double>(mags_.size() + 1, 0.0));
    for (std::size_t i = 0; i < g_.size(); ++i) {
      double r[3];
      GravityResidual{g_[i], 1.0}(orientation_[i].data(), &gravity_, r);
      out[i][0] = Eigen::Map<Eigen::Vector3d>(r).norm() / sigma_[0];
      for (std::size_t m = 0; m < mags_.size(); ++m) {
        const FitMagnetometer& k = mags_[m];
        const double* p = axial_[k.axial_block].data();
        if (k.axial.size() == 1)
          FieldResidual<1>{k.readings[i], k.axial, 1.0}(orientation_[i].data(), field_.data(), p, cross_[m].data(), r);
        else
          FieldResidual<2>{k.readings[i], k.axial, 1.0}(orientation_[i].data(), field_.data(), p, cross_[m].data(), r);
        out[i][m + 1] = Eigen::Map<Eigen::Vector3d>(r).norm() / sigma_[m + 1];
      }
    }
    return out;
  }

  std::size_t num_residuals() const override { return residuals_; }
  std::size_t num_parameters() override { return 3 * g_.size() + num_global(); }
  std::vector<detail::ParameterBlock> free_blocks() override {
    std::vector<detail::ParameterBlock> out;
    for (double* b : global_blocks()) out.push_back({b, {}});
    for (auto& o : orientation_) out.push_back({o.data(), {}});
    return out;
  }
  ceres::Problem& problem() override { return *problem_; }

  void omit_rejected(bool on) { omit_rejected_ = on; }

  /// The global blocks in θ's order first (axial, cross), then the field [F, I] and G.
  std::vector<double*> global_blocks() {
    std::vector<double*> out;
    for (auto& a : axial_) out.push_back(a.data());
    for (auto& c : cross_) out.push_back(c.data());
    out.push_back(field_.data());
    out.push_back(&gravity_);
    return out;
  }
  std::size_t num_global() const {
    std::size_t n = 2 * cross_.size() + 3;
    for (const auto& a : axial_) n += a.size();
    return n;
  }
  std::size_t num_theta() const { return num_global() - 3; }
  /// θ: the axial blocks, then the cross-axial ones.
  Eigen::VectorXd theta() const {
    Eigen::VectorXd t(static_cast<Eigen::Index>(num_theta()));
    Eigen::Index j = 0;
    for (const auto& a : axial_)
      for (double v : a) t[j++] = v;
    for (const auto& c : cross_) t[j++] = c[0], t[j++] = c[1];
    return t;
  }
  const std::array<double, 2>& field() const { return field_; }
  double gravity() const { return gravity_; }
  const std::vector<std::array<double, 3>>& orientations() const { return orientation_; }
  const std::vector<FitMagnetometer>& mags() const { return mags_; }

 private:
  static bool rejected(const detail::LossSettings& loss, std::size_t i) {
    if (loss.rejected.empty()) return false;
    return std::any_of(loss.rejected[i].begin(), loss.rejected[i].end(), [](bool b) { return b; });
  }

  void add(ceres::CostFunction* cost, ceres::LossFunction* loss, const std::vector<double*>& blocks) {
    problem_->AddResidualBlock(cost, loss, blocks);
    residuals_ += static_cast<std::size_t>(cost->num_residuals());
  }

  /// Priors: N(F₀, σ_F), N(I₀, σ_I) on the field where a reference is used; N(0, σ) on every
  /// interference term (ceres::NormalPrior: r = A (x − b)).
  void add_priors() {
    if (reference_) {
      ceres::Matrix A = ceres::Matrix::Zero(2, 2);
      A(0, 0) = 1.0 / reference_->field_sigma_nT;
      A(1, 1) = 1.0 / reference_->dip_sigma_rad;
      ceres::Vector b(2);
      b << reference_->field_nT, reference_->dip_rad;
      add(new ceres::NormalPrior(A, b), nullptr, {field_.data()});
    }
    std::size_t j = 0;
    for (auto& a : axial_) {
      ceres::Matrix A = ceres::Matrix::Zero(static_cast<int>(a.size()), static_cast<int>(a.size()));
      for (std::size_t t = 0; t < a.size(); ++t) A(static_cast<int>(t), static_cast<int>(t)) = 1.0 / axial_prior_[j++];
      add(new ceres::NormalPrior(A, ceres::Vector::Zero(static_cast<int>(a.size()))), nullptr, {a.data()});
    }
    for (auto& c : cross_) {
      const ceres::Matrix A = ceres::Matrix::Identity(2, 2) / cross_prior_;
      add(new ceres::NormalPrior(A, ceres::Vector::Zero(2)), nullptr, {c.data()});
    }
  }

  /// The start: each station as survey_station turns it (the magnetometers' mean), the field
  /// from the reference (or the stations' mean total and dip), the gravity their mean.
  void start() {
    double F = 0, dip = 0, G = 0;
    for (std::size_t i = 0; i < g_.size(); ++i) {
      Eigen::Vector3d b = Eigen::Vector3d::Zero();
      for (const auto& m : mags_) b += m.readings[i];
      b /= static_cast<double>(mags_.size());
      const Orientation o = orientation_from(g_[i], b);
      orientation_.push_back({o.azimuth, o.pitch, o.roll});
      F += b.norm(), dip += dip_angle(g_[i], b), G += g_[i].norm();
    }
    const double n = static_cast<double>(g_.size());
    field_ = reference_ ? std::array<double, 2>{reference_->field_nT, reference_->dip_rad}
                        : std::array<double, 2>{F / n, dip / n};
    gravity_ = G / n;
  }

  std::vector<Eigen::Vector3d> g_;
  std::vector<FitMagnetometer> mags_;
  std::optional<ReferencePrior> reference_;
  std::vector<double> axial_prior_;
  double cross_prior_;
  std::vector<std::array<double, 3>> orientation_;
  std::vector<std::vector<double>> axial_;
  std::vector<std::array<double, 2>> cross_;
  std::array<double, 2> field_{0.0, 0.0};
  double gravity_ = 0.0;
  std::vector<double> sigma_;
  bool omit_rejected_ = false;
  std::size_t residuals_ = 0;
  std::unique_ptr<ceres::Problem> problem_;
};

}  // namespace hddcal::detail
