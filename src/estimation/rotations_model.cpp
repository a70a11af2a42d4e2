#include "estimation/rotations_model.hpp"

#include <fmt/format.h>

#include "estimation/solver.hpp"
#include "hddcal/core/errors.hpp"

namespace hddcal::detail {
namespace {
std::array<double, 3> arr(const Eigen::Vector3d& v) { return {v[0], v[1], v[2]}; }
}  // namespace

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
    angles_.push_back(arr(start.angles[k]));
    offsets_.push_back(arr(start.offsets[k]));
    fields_.push_back(arr(start.fields[k]));
  }
  roll_ = start.roll;
  azimuth_ = start.azimuth;
  tilt_ = {start.tilt[0], start.tilt[1]};
}

void RotationsProblem::build(const std::vector<double>& sigma, const LossSettings& loss) {
  const std::size_t nt = rec_.triads.size();
  if (sigma.size() != nt) throw ArgumentError("ml model: one σ per triad is needed");
  sigma_ = sigma;
  blocks_.clear();
  block_step_.clear();
  problem_ = new_problem(std::move(problem_));
  auto& p = *problem_;
  for (std::size_t s = 0; s < roll_idx_.size(); ++s)
    for (std::size_t k = 0; k < nt; ++k) {
      auto* cost = new ceres::AutoDiffCostFunction<RollResidual, 3, 1, 3, 3, 3>(
          new RollResidual{rec_.steps[roll_idx_[s]].readings[k], 1.0 / sigma[k]});
      blocks_.push_back(p.AddResidualBlock(cost, block_loss(loss, roll_idx_[s], k), &roll_[s], angles_[k].data(),
                                           offsets_[k].data(), fields_[k].data()));
      block_step_.emplace_back(roll_idx_[s], k);
    }
  for (std::size_t s = 0; s < az_idx_.size(); ++s)
    for (std::size_t k = 0; k < nt; ++k) {
      auto* cost = new ceres::AutoDiffCostFunction<AzimuthResidual, 3, 1, 3, 3, 3, 2>(
          new AzimuthResidual{rec_.steps[az_idx_[s]].readings[k], 1.0 / sigma[k]});
      blocks_.push_back(p.AddResidualBlock(cost, block_loss(loss, az_idx_[s], k), &azimuth_[s], angles_[k].data(),
                                           offsets_[k].data(), fields_[k].data(), tilt_.data()));
      block_step_.emplace_back(az_idx_[s], k);
    }
  // Gravity in W is [0, 0, g]: only its magnitude is free.
  p.SetManifold(fields_[rec_.accelerometer()].data(), new ceres::SubsetManifold(3, {0, 1}));
  if (!estimate_tilt_) p.SetParameterBlockConstant(tilt_.data());
}

ceres::Solver::Summary RotationsProblem::solve(int max_iterations, bool coarse) {
  // The step angles touch only their own step's residuals: eliminate them (Schur complement),
  // leaving a small dense system in the triad, field and tilt parameters.
  std::vector<double*> steps;
  for (auto& a : roll_) steps.push_back(&a);
  for (auto& a : azimuth_) steps.push_back(&a);
  return solve_schur(*problem_, steps, max_iterations, coarse);
}

MlParameters RotationsProblem::parameters() const {
  MlParameters out;
  for (std::size_t k = 0; k < angles_.size(); ++k) {
    out.angles.emplace_back(angles_[k][0], angles_[k][1], angles_[k][2]);
    out.offsets.emplace_back(offsets_[k][0], offsets_[k][1], offsets_[k][2]);
    out.fields.emplace_back(fields_[k][0], fields_[k][1], fields_[k][2]);
  }
  out.roll = roll_;
  out.azimuth = azimuth_;
  out.tilt = {tilt_[0], tilt_[1]};
  return out;
}

StepNorms RotationsProblem::step_residual_norms() {
  StepNorms out(rec_.steps.size(), std::vector<double>(angles_.size(), 0.0));
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    double cost = 0;
    problem_->EvaluateResidualBlock(blocks_[b], false, &cost, nullptr, nullptr);
    out[block_step_[b].first][block_step_[b].second] = std::sqrt(2.0 * cost);
  }
  return out;
}

std::vector<double> RotationsProblem::rms_per_triad() {
  std::vector<double> ssr(angles_.size(), 0.0);
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    double cost = 0;
    problem_->EvaluateResidualBlock(blocks_[b], false, &cost, nullptr, nullptr);
    ssr[block_step_[b].second] += 2.0 * cost;
  }
  const double n = 3.0 * static_cast<double>(roll_idx_.size() + az_idx_.size());
  for (std::size_t k = 0; k < ssr.size(); ++k) ssr[k] = sigma_[k] * std::sqrt(ssr[k] / n);
  return ssr;
}

std::vector<RotationsProblem::Block> RotationsProblem::ordered_blocks() {
  std::vector<Block> out;
  const std::size_t acc = rec_.accelerometer();
  for (std::size_t k = 0; k < angles_.size(); ++k) {
    const int owner = static_cast<int>(k);
    out.push_back({angles_[k].data(), 3, Quantity::Misalignment, owner});
    out.push_back({offsets_[k].data(), 3, Quantity::Offset, owner});
    out.push_back({fields_[k].data(), k == acc ? 1 : 3, Quantity::Field, owner});
  }
  if (estimate_tilt_) out.push_back({tilt_.data(), 2, Quantity::TurntableTilt, -1});
  for (std::size_t s = 0; s < roll_.size(); ++s)
    out.push_back({&roll_[s], 1, Quantity::StepAngle, static_cast<int>(roll_idx_[s])});
  for (std::size_t s = 0; s < azimuth_.size(); ++s)
    out.push_back({&azimuth_[s], 1, Quantity::StepAngle, static_cast<int>(az_idx_[s])});
  return out;
}

std::size_t RotationsProblem::num_parameters() {
  std::size_t n = 0;
  for (const auto& b : ordered_blocks()) n += static_cast<std::size_t>(b.size);
  return n;
}

std::vector<ParameterBlock> RotationsProblem::free_blocks() {
  std::vector<ParameterBlock> out;
  const std::size_t acc = rec_.accelerometer();
  for (const auto& b : ordered_blocks()) {
    ParameterBlock pb{b.ptr, {}};
    for (int i = 0; i < b.size; ++i) {
      // Gravity's one free component is its magnitude, the z of [0, 0, g].
      const bool gravity = b.quantity == Quantity::Field && b.owner == static_cast<int>(acc);
      const ParameterId id{b.quantity, b.owner, gravity ? 2 : i};
      pb.columns.push_back({id, parameter_label(id, rec_)});
    }
    out.push_back(std::move(pb));
  }
  return out;
}

}  // namespace hddcal::detail
