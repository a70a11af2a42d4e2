#include "estimation/rotations_model.hpp"

#include <optional>

#include <fmt/format.h>

#include "estimation/solver.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/core/statistics.hpp"
#include "hddcal/procedure/coverage.hpp"

namespace hddcal::detail {
namespace {

using RowJacobian3 = Eigen::Matrix<double, 3, kTriadBlockSize, Eigen::RowMajor>;

}  // namespace

MisalignmentJacobian::MisalignmentJacobian(const double* gde) {
  if (gde) angles = {gde[0], gde[1], gde[2]};
  const Eigen::Matrix3d Tz_g = Tz(angles[0]), Ty_d = Ty(angles[1]), Tx_e = Tx(angles[2]);
  C = Tz_g * Ty_d * Tx_e;
  dC = {dTz(angles[0]) * Ty_d * Tx_e, Tz_g * dTy(angles[1]) * Tx_e, Tz_g * Ty_d * dTx(angles[2])};
}

TiltJacobian::TiltJacobian(const double* t) {
  if (t) tau = {t[0], t[1]};
  const Eigen::Matrix3d Tx_t = Tx(tau[0]), Ty_t = Ty(tau[1]);
  theta = Tx_t * Ty_t;
  dtheta = {dTx(tau[0]) * Ty_t, Tx_t * dTy(tau[1])};
}

AzimuthStepJacobian::AzimuthStepJacobian(double p, const TiltJacobian& tilt) : psi(p), tau(tilt.tau) {
  const Eigen::Matrix3d Tz_p = Tz(psi);
  const Eigen::Matrix3d Tz_theta = Tz_p * tilt.theta;
  A = tilt.theta.transpose() * Tz_theta;
  dA_dpsi = tilt.theta.transpose() * dTz(psi) * tilt.theta;
  for (std::size_t i = 0; i < 2; ++i)
    dA_dtau[i] = tilt.dtheta[i].transpose() * Tz_theta + tilt.theta.transpose() * Tz_p * tilt.dtheta[i];
}

SharedRotations::SharedRotations(const std::vector<std::array<double, kTriadBlockSize>>& triads,
                                 const std::vector<double>& azimuth, const std::array<double, 2>& tilt)
    : triads_(triads), azimuth_(azimuth), tilt_(tilt) {
  update();
}

void SharedRotations::PrepareForEvaluation(bool, bool new_evaluation_point) {
  if (new_evaluation_point) update();
}

void SharedRotations::update() {
  triad_.clear();
  for (const auto& x : triads_) triad_.emplace_back(x.data() + kTriadAngles);
  const TiltJacobian tilt(tilt_.data());
  azimuth_step_.clear();
  for (double psi : azimuth_) azimuth_step_.emplace_back(psi, tilt);
}

void triad_residual(const Eigen::Vector3d& measured, double w, const double* triad, const MisalignmentJacobian& M,
                    const Eigen::Matrix3d& A, double* r, double* J_triad) {
  const Eigen::Map<const Eigen::Vector3d> o(triad + kTriadOffset), f_W(triad + kTriadField);
  const Eigen::Vector3d f_H = A * f_W;
  Eigen::Map<Eigen::Vector3d> residual(r);
  residual = (measured - M.C * f_H - o) * w;
  if (!J_triad) return;
  Eigen::Map<RowJacobian3> J(J_triad);
  for (int a = 0; a < 3; ++a) J.col(kTriadAngles + a) = -w * (M.dC[static_cast<std::size_t>(a)] * f_H);
  J.block<3, 3>(0, kTriadOffset) = -w * Eigen::Matrix3d::Identity();
  J.block<3, 3>(0, kTriadField) = -w * (M.C * A);
}

namespace {

/// The shared Jacobian when it was computed at `params`, else `local` computed there.
template <typename Shared>
const Shared& at_point(const Shared* shared, const double* params, std::optional<Shared>& local) {
  if (shared && shared->computed_at(params)) return *shared;
  return local.emplace(params);
}

}  // namespace

bool RollCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const double phi = parameters[0][0];
  const double* triad = parameters[1];
  std::optional<MisalignmentJacobian> local;
  const MisalignmentJacobian& M = at_point(shared_, triad + kTriadAngles, local);
  triad_residual(measured_, *w_, triad, M, Tx(phi), residuals, jacobians ? jacobians[1] : nullptr);
  if (jacobians && jacobians[0]) {
    Eigen::Map<Eigen::Vector3d> J_phi(jacobians[0]);
    J_phi = -*w_ * (M.C * (dTx(phi) * Eigen::Map<const Eigen::Vector3d>(triad + kTriadField)));
  }
  return true;
}

bool AzimuthCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const double psi = parameters[0][0];
  const double* triad = parameters[1];
  std::optional<MisalignmentJacobian> local;
  const MisalignmentJacobian& M = at_point(shared_, triad + kTriadAngles, local);
  std::optional<AzimuthStepJacobian> local_step;
  const AzimuthStepJacobian& S = shared_step_ && shared_step_->computed_at(psi, parameters[2])
                                     ? *shared_step_
                                     : local_step.emplace(psi, parameters[2]);
  triad_residual(measured_, *w_, triad, M, S.A, residuals, jacobians ? jacobians[1] : nullptr);
  if (!jacobians) return true;
  const Eigen::Map<const Eigen::Vector3d> f_W(triad + kTriadField);
  if (jacobians[0]) {
    Eigen::Map<Eigen::Vector3d> J_psi(jacobians[0]);
    J_psi = -*w_ * (M.C * (S.dA_dpsi * f_W));
  }
  if (jacobians[2]) {
    Eigen::Map<Eigen::Matrix<double, 3, 2, Eigen::RowMajor>> J(jacobians[2]);
    for (std::size_t i = 0; i < 2; ++i) J.col(static_cast<Eigen::Index>(i)) = -*w_ * (M.C * (S.dA_dtau[i] * f_W));
  }
  return true;
}

MlParameters initial_parameters(const Recording& rec) {
  MlParameters p;
  const auto roll_idx = rec.steps_of(StepKind::Roll);
  p.roll = initial_step_angles(rec, StepKind::Roll);
  p.azimuth = initial_step_angles(rec, StepKind::Azimuth);
  const std::size_t acc = rec.accelerometer();
  std::vector<double> g;
  for (const auto& s : rec.steps) g.push_back(s.readings[acc].norm());
  for (std::size_t k = 0; k < rec.triads.size(); ++k) {
    p.angles.push_back(Eigen::Vector3d::Zero());
    p.offsets.push_back(Eigen::Vector3d::Zero());
    if (k == acc) {
      p.fields.emplace_back(0.0, 0.0, median(g));
    } else {
      // f_H = Tx(φ0) f_W at roll step 0, misalignment and offset neglected.
      p.fields.push_back(Tx(p.roll[0]).transpose() * rec.steps[roll_idx[0]].readings[k]);
    }
  }
  return p;
}

RotationsProblem::RotationsProblem(const Recording& rec, const MlParameters& start, bool estimate_tilt)
    : rec_(rec),
      roll_idx_(rec.steps_of(StepKind::Roll)),
      az_idx_(rec.steps_of(StepKind::Azimuth)),
      estimate_tilt_(estimate_tilt) {
  const std::size_t nt = rec.triads.size();
  if (start.angles.size() != nt || start.offsets.size() != nt || start.fields.size() != nt ||
      start.roll.size() != roll_idx_.size() || start.azimuth.size() != az_idx_.size())
    throw ArgumentError("ml model: parameter sizes do not match the recording");
  for (std::size_t k = 0; k < nt; ++k) {
    std::array<double, kTriadBlockSize> x{};
    for (int a = 0; a < 3; ++a) {
      x[static_cast<std::size_t>(kTriadAngles + a)] = start.angles[k][a];
      x[static_cast<std::size_t>(kTriadOffset + a)] = start.offsets[k][a];
      x[static_cast<std::size_t>(kTriadField + a)] = start.fields[k][a];
    }
    triads_.push_back(x);
  }
  inv_sigma_.assign(nt, 1.0);
  roll_ = start.roll;
  azimuth_ = start.azimuth;
  tilt_ = {start.tilt[0], start.tilt[1]};
}

void RotationsProblem::build(const std::vector<double>& sigma, const LossSettings& loss) {
  const std::size_t nt = rec_.triads.size();
  if (sigma.size() != nt) throw ArgumentError("ml model: one σ per triad is needed");
  sigma_ = sigma;
  norms_.reset();
  for (std::size_t k = 0; k < nt; ++k) inv_sigma_[k] = 1.0 / sigma[k];
  // Built once: a later build only changes σ (the costs read inv_sigma_) and the losses, so the
  // problem's structure, and the solver's analysis of it, stay.
  if (problem_) {
    for (std::size_t b = 0; b < losses_.size(); ++b)
      losses_[b]->Reset(block_loss(loss, block_step_[b].first, block_step_[b].second), ceres::TAKE_OWNERSHIP);
    return;
  }
  shared_ = std::make_unique<SharedRotations>(triads_, azimuth_, tilt_);
  problem_ = new_problem(nullptr, shared_.get());
  auto& p = *problem_;
  auto add = [&](ceres::CostFunction* cost, std::size_t step, std::size_t k, std::vector<double*> blocks) {
    losses_.push_back(new ceres::LossFunctionWrapper(block_loss(loss, step, k), ceres::TAKE_OWNERSHIP));
    p.AddResidualBlock(cost, losses_.back(), blocks);
    costs_.emplace_back(cost, blocks);
    block_step_.emplace_back(step, k);
  };
  for (std::size_t s = 0; s < roll_idx_.size(); ++s)
    for (std::size_t k = 0; k < nt; ++k)
      add(new RollCost(rec_.steps[roll_idx_[s]].readings[k], &inv_sigma_[k], &shared_->triad(k)), roll_idx_[s], k,
          {&roll_[s], triads_[k].data()});
  for (std::size_t s = 0; s < az_idx_.size(); ++s)
    for (std::size_t k = 0; k < nt; ++k)
      add(new AzimuthCost(rec_.steps[az_idx_[s]].readings[k], &inv_sigma_[k], &shared_->triad(k), &shared_->azimuth_step(s)),
          az_idx_[s], k,
          {&azimuth_[s], triads_[k].data(), tilt_.data()});
  // Gravity in W is [0, 0, g]: only its magnitude is free.
  p.SetManifold(triads_[rec_.accelerometer()].data(),
                new ceres::SubsetManifold(kTriadBlockSize, {kTriadField, kTriadField + 1}));
  if (!estimate_tilt_) p.SetParameterBlockConstant(tilt_.data());
}

ceres::Solver::Summary RotationsProblem::solve(int max_iterations, SolveStage stage) {
  // The step angles touch only their own step's residuals: eliminate them (Schur complement),
  // leaving a small dense system in the triad, field and tilt parameters.
  std::vector<double*> steps;
  for (auto& a : roll_) steps.push_back(&a);
  for (auto& a : azimuth_) steps.push_back(&a);
  norms_.reset();
  return solve_schur(*problem_, steps, max_iterations, stage, stop);
}

MlParameters RotationsProblem::parameters() const {
  MlParameters out;
  for (const auto& x : triads_) {
    out.angles.emplace_back(x[kTriadAngles], x[kTriadAngles + 1], x[kTriadAngles + 2]);
    out.offsets.emplace_back(x[kTriadOffset], x[kTriadOffset + 1], x[kTriadOffset + 2]);
    out.fields.emplace_back(x[kTriadField], x[kTriadField + 1], x[kTriadField + 2]);
  }
  out.roll = roll_;
  out.azimuth = azimuth_;
  out.tilt = {tilt_[0], tilt_[1]};
  return out;
}

StepNorms RotationsProblem::step_residual_norms() {
  // Once per solved point and σ: the robust-fit driver and the result both ask for them.
  if (norms_) return *norms_;
  StepNorms out(rec_.steps.size(), std::vector<double>(triads_.size(), 0.0));
  shared_->update();  // the parameters may have changed since the last evaluation
  for (std::size_t b = 0; b < costs_.size(); ++b) {
    Eigen::Vector3d r;
    if (!costs_[b].first->Evaluate(costs_[b].second.data(), r.data(), nullptr))
      throw SolverError("ml model: a residual could not be evaluated");
    out[block_step_[b].first][block_step_[b].second] = r.norm();
  }
  norms_ = out;
  return out;
}

std::vector<double> RotationsProblem::rms_per_triad() {
  // σ_k √(Σ |r/σ_k|² / n) over the triad's blocks.
  std::vector<double> ssr(triads_.size(), 0.0);
  for (const auto& step : step_residual_norms())
    for (std::size_t k = 0; k < step.size(); ++k) ssr[k] += step[k] * step[k];
  const double n = 3.0 * static_cast<double>(roll_idx_.size() + az_idx_.size());
  for (std::size_t k = 0; k < ssr.size(); ++k) ssr[k] = sigma_[k] * std::sqrt(ssr[k] / n);
  return ssr;
}

std::vector<ParameterBlock> RotationsProblem::free_blocks() {
  // Per triad misalignment, offset and field (gravity: its magnitude only, the z of [0, 0, g]),
  // the tilt, then the step angles.
  std::vector<ParameterBlock> out;
  auto add = [&](ParameterBlock& b, Quantity q, int owner, int component) {
    const ParameterId id{q, owner, component};
    b.columns.push_back({id, parameter_label(id, rec_)});
  };
  const std::size_t acc = rec_.accelerometer();
  for (std::size_t k = 0; k < triads_.size(); ++k) {
    const int owner = static_cast<int>(k);
    ParameterBlock b{triads_[k].data(), {}};
    for (Quantity q : {Quantity::Misalignment, Quantity::Offset})
      for (int c = 0; c < 3; ++c) add(b, q, owner, c);
    for (int c = k == acc ? 2 : 0; c < 3; ++c) add(b, Quantity::Field, owner, c);
    out.push_back(std::move(b));
  }
  if (estimate_tilt_) {
    ParameterBlock b{tilt_.data(), {}};
    for (int c = 0; c < 2; ++c) add(b, Quantity::TurntableTilt, -1, c);
    out.push_back(std::move(b));
  }
  for (std::size_t s = 0; s < roll_.size(); ++s) {
    ParameterBlock b{&roll_[s], {}};
    add(b, Quantity::StepAngle, static_cast<int>(roll_idx_[s]), 0);
    out.push_back(std::move(b));
  }
  for (std::size_t s = 0; s < azimuth_.size(); ++s) {
    ParameterBlock b{&azimuth_[s], {}};
    add(b, Quantity::StepAngle, static_cast<int>(az_idx_[s]), 0);
    out.push_back(std::move(b));
  }
  return out;
}

std::size_t RotationsProblem::num_parameters() {
  // free_blocks()' columns, without their labels: per triad 9 (the accelerometer 7), the tilt's
  // 2, one per step.
  return kTriadBlockSize * triads_.size() - 2 + (estimate_tilt_ ? 2 : 0) + roll_.size() + azimuth_.size();
}

}  // namespace hddcal::detail
