#include "estimation/rotations_model.hpp"

#include <fmt/format.h>

#include "hddcal/core/errors.hpp"
#include "estimation/solver.hpp"
#include "estimation/robust_fit.hpp"

namespace hddcal::detail {

MlProblem::MlProblem(const Recording& rec, const MlParameters& start,
                     const std::vector<double>& sigma, bool estimate_tilt, double huber_sigma,
                     const std::vector<std::vector<bool>>& rejected)
    : rec_(rec),
      roll_idx_(rec.steps_of(Rotation::Roll)),
      az_idx_(rec.steps_of(Rotation::Azimuth)),
      sigma_(sigma),
      estimate_tilt_(estimate_tilt) {
  const std::size_t nt = rec.triads.size();
  if (start.angles.size() != nt || start.offsets.size() != nt || start.fields.size() != nt ||
      sigma.size() != nt || start.roll.size() != roll_idx_.size() ||
      start.azimuth.size() != az_idx_.size())
    throw ArgumentError("ml model: parameter sizes do not match the recording");
  auto arr = [](const Eigen::Vector3d& v) { return std::array<double, 3>{v[0], v[1], v[2]}; };
  for (std::size_t k = 0; k < nt; ++k) {
    angles.push_back(arr(start.angles[k]));
    offsets.push_back(arr(start.offsets[k]));
    fields.push_back(arr(start.fields[k]));
  }
  roll = start.roll;
  azimuth = start.azimuth;
  tilt = {start.tilt[0], start.tilt[1]};

  ceres::Problem::Options po;
  po.enable_fast_removal = false;
  problem_ = std::make_unique<ceres::Problem>(po);
  auto& p = *problem_;
  // Huber on the whitened norm of each step and triad; gross outliers of a previous solution
  // (rejected) keep a tiny weight.
  auto loss = [&](std::size_t step, std::size_t k) {
    return block_loss(huber_sigma, !rejected.empty() && rejected[step][k]);
  };

  for (std::size_t s = 0; s < roll_idx_.size(); ++s)
    for (std::size_t k = 0; k < nt; ++k) {
      auto* cost = new ceres::AutoDiffCostFunction<RollResidual, 3, 1, 3, 3, 3>(
          new RollResidual{rec.steps[roll_idx_[s]].readings[k], 1.0 / sigma[k]});
      auto id = p.AddResidualBlock(cost, loss(roll_idx_[s], k), &roll[s], angles[k].data(), offsets[k].data(),
                                   fields[k].data());
      blocks_.emplace_back(id, k);
      block_step_.emplace_back(roll_idx_[s], k);
    }
  for (std::size_t s = 0; s < az_idx_.size(); ++s)
    for (std::size_t k = 0; k < nt; ++k) {
      auto* cost = new ceres::AutoDiffCostFunction<AzimuthResidual, 3, 1, 3, 3, 3, 2>(
          new AzimuthResidual{rec.steps[az_idx_[s]].readings[k], 1.0 / sigma[k]});
      auto id = p.AddResidualBlock(cost, loss(az_idx_[s], k), &azimuth[s], angles[k].data(),
                                   offsets[k].data(), fields[k].data(), tilt.data());
      blocks_.emplace_back(id, k);
      block_step_.emplace_back(az_idx_[s], k);
    }
  // Gravity in W is [0, 0, g]: only its magnitude is free.
  const std::size_t acc = rec.accelerometer();
  p.SetManifold(fields[acc].data(), new ceres::SubsetManifold(3, {0, 1}));
  if (!estimate_tilt_) p.SetParameterBlockConstant(tilt.data());
}

ceres::Solver::Summary MlProblem::solve(int max_iterations) {
  // The step angles touch only their own step's residuals: eliminate them (Schur complement),
  // leaving a small dense system in the triad, field and tilt parameters.
  std::vector<double*> steps;
  for (auto& a : roll) steps.push_back(&a);
  for (auto& a : azimuth) steps.push_back(&a);
  return solve_schur(*problem_, steps, max_iterations);
}

MlParameters MlProblem::parameters() const {
  MlParameters out;
  for (std::size_t k = 0; k < angles.size(); ++k) {
    out.angles.emplace_back(angles[k][0], angles[k][1], angles[k][2]);
    out.offsets.emplace_back(offsets[k][0], offsets[k][1], offsets[k][2]);
    out.fields.emplace_back(fields[k][0], fields[k][1], fields[k][2]);
  }
  out.roll = roll;
  out.azimuth = azimuth;
  out.tilt = {tilt[0], tilt[1]};
  return out;
}

std::vector<std::vector<double>> MlProblem::step_residual_norms() {
  std::vector<std::vector<double>> out(rec_.steps.size(), std::vector<double>(angles.size(), 0.0));
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    double cost = 0;
    problem_->EvaluateResidualBlock(blocks_[b].first, false, &cost, nullptr, nullptr);
    out[block_step_[b].first][block_step_[b].second] = std::sqrt(2.0 * cost);
  }
  return out;
}

std::vector<double> MlProblem::weighted_ssr_per_triad() {
  std::vector<double> ssr(angles.size(), 0.0);
  for (const auto& [id, k] : blocks_) {
    double cost = 0;
    problem_->EvaluateResidualBlock(id, false, &cost, nullptr, nullptr);
    ssr[k] += 2.0 * cost;
  }
  return ssr;
}

std::vector<double> MlProblem::rms_per_triad() {
  auto ssr = weighted_ssr_per_triad();
  const double n = 3.0 * static_cast<double>(roll_idx_.size() + az_idx_.size());
  for (std::size_t k = 0; k < ssr.size(); ++k) ssr[k] = sigma_[k] * std::sqrt(ssr[k] / n);
  return ssr;
}

std::vector<MlProblem::BlockInfo> MlProblem::ordered_blocks() const {
  std::vector<BlockInfo> out;
  auto* self = const_cast<MlProblem*>(this);
  const std::size_t acc = rec_.accelerometer();
  for (std::size_t k = 0; k < angles.size(); ++k) {
    const auto& n = rec_.triads[k].name;
    out.push_back({self->angles[k].data(), 3, n + " misalignment"});
    out.push_back({self->offsets[k].data(), 3, n + " offset"});
    out.push_back({self->fields[k].data(), k == acc ? 1 : 3, k == acc ? "gravity magnitude" : n + " field"});
  }
  if (estimate_tilt_) out.push_back({self->tilt.data(), 2, "turntable tilt"});
  for (std::size_t s = 0; s < roll.size(); ++s)
    out.push_back({self->roll.data() + s, 1, fmt::format("roll step {} angle", rec_.steps[roll_idx_[s]].index)});
  for (std::size_t s = 0; s < azimuth.size(); ++s)
    out.push_back({self->azimuth.data() + s, 1,
                   fmt::format("azimuth step {} angle", rec_.steps[az_idx_[s]].index)});
  return out;
}

std::size_t MlProblem::num_parameters() const {
  std::size_t n = 0;
  for (const auto& b : ordered_blocks()) n += static_cast<std::size_t>(b.size);
  return n;
}

std::vector<int> MlProblem::angle_columns() const {
  std::vector<int> cols;
  int c = 0;
  for (const auto& b : ordered_blocks()) {
    for (const auto& a : angles)
      if (b.ptr == a.data()) cols.push_back(c);
    c += b.size;
  }
  return cols;
}

Eigen::MatrixXd MlProblem::jacobian(std::vector<std::string>* column_names) {
  const auto blocks = ordered_blocks();
  std::vector<double*> ptrs;
  for (const auto& b : blocks) ptrs.push_back(b.ptr);
  Eigen::MatrixXd J = dense_jacobian(*problem_, ptrs);
  if (column_names) {
    column_names->clear();
    static const char* xyz[] = {" x", " y", " z"};
    static const char* ang[] = {" (azimuth)", " (pitch)", " (roll)"};
    for (const auto& b : blocks)
      for (int i = 0; i < b.size; ++i) {
        if (b.size == 1) column_names->push_back(b.name);
        else if (b.name.ends_with("misalignment")) column_names->push_back(b.name + ang[i]);
        else column_names->push_back(b.name + xyz[i]);
      }
  }
  return J;
}

}  // namespace hddcal::detail
