#include "estimation/general_model.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>

#include "hddcal/core/errors.hpp"
#include "estimation/solver.hpp"
#include "estimation/robust_fit.hpp"

namespace hddcal::detail {
namespace {

/// r = (m_measured − (K C R f + o)) / σ for an orientation R of the housing in W.
template <typename T>
void whitened(const Eigen::Vector3d& measured, double inv_sigma, const T* K, const T* angles, const T* offset,
              const T* field, const Matrix3<T>& R, T* r) {
  const Vector3<T> m = sensor_reading(K, angles, offset, Vector3<T>(R * Vector3<T>(field[0], field[1], field[2])));
  for (int a = 0; a < 3; ++a) r[a] = (T(measured[a]) - m[a]) * inv_sigma;
}

/// Roll step of a group: R = Tx(φ) Ty(θ_g) Tz(ψ_g).
struct GroupRollResidual {
  Eigen::Vector3d measured;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* K, const T* angles, const T* offset, const T* field, const T* phi, const T* pointing,
                  T* r) const {
    whitened(measured, inv_sigma, K, angles, offset, field, Matrix3<T>(Tx(phi[0]) * Ty(pointing[0]) * Tz(pointing[1])), r);
    return true;
  }
};

/// Static shot: R = R(q), q = [x, y, z, w] (Eigen's storage order).
struct StaticResidual {
  Eigen::Vector3d measured;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* K, const T* angles, const T* offset, const T* field, const T* q, T* r) const {
    const Eigen::Quaternion<T> quat(q[3], q[0], q[1], q[2]);
    whitened(measured, inv_sigma, K, angles, offset, field, Matrix3<T>(quat.toRotationMatrix()), r);
    return true;
  }
};

/// Azimuth step: R = Θᵀ Tz(ψ) Θ Ty(θ_a) Tz(ψ_a), Θ = Tx(τx) Ty(τy).
struct TurnResidual {
  Eigen::Vector3d measured;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* K, const T* angles, const T* offset, const T* field, const T* psi, const T* start,
                  const T* tilt, T* r) const {
    const Matrix3<T> theta = Tx(tilt[0]) * Ty(tilt[1]);
    const Matrix3<T> R = theta.transpose() * Tz(psi[0]) * theta * Ty(start[0]) * Tz(start[1]);
    whitened(measured, inv_sigma, K, angles, offset, field, R, r);
    return true;
  }
};

}  // namespace

GeneralProblem::GeneralProblem(const Recording& rec, const std::vector<int>& group_of_step,
                               const GeneralParameters& start, bool scalar, bool estimate_tilt)
    : rec_(rec), group_of_step_(group_of_step), p_(start), scalar_(scalar), estimate_tilt_(estimate_tilt) {
  const std::size_t nt = rec.triads.size(), ns = rec.steps.size();
  if (p_.K.size() != nt || p_.angles.size() != nt || p_.offsets.size() != nt || p_.fields.size() != nt ||
      p_.phi.size() != ns || p_.q.size() != ns || p_.psi.size() != ns || group_of_step.size() != ns)
    throw ArgumentError("general model: parameter sizes do not match the recording");
  has_azimuth_ = !rec.steps_of(StepKind::Azimuth).empty();
}

void GeneralProblem::build(const std::vector<double>& sigma, const LossSettings& loss) {
  const std::size_t nt = rec_.triads.size(), ns = rec_.steps.size();
  if (sigma.size() != nt) throw ArgumentError("general model: one σ per triad is needed");
  blocks_.clear();
  fixed_.clear();
  problem_ = new_problem(std::move(problem_));
  auto& P = *problem_;
  for (std::size_t i = 0; i < ns; ++i) {
    const Step& s = rec_.steps[i];
    for (std::size_t k = 0; k < nt; ++k) {
      ceres::LossFunction* lf = block_loss(loss, i, k);
      double* common[] = {p_.K[k].data(), p_.angles[k].data(), p_.offsets[k].data(), p_.fields[k].data()};
      const double w = 1.0 / sigma[k];
      ceres::ResidualBlockId id = nullptr;
      if (s.rotation == StepKind::Roll) {
        auto* cost = new ceres::AutoDiffCostFunction<GroupRollResidual, 3, 6, 3, 3, 3, 1, 2>(
            new GroupRollResidual{s.readings[k], w});
        id = P.AddResidualBlock(cost, lf, common[0], common[1], common[2], common[3], &p_.phi[i],
                                p_.pointing[static_cast<std::size_t>(group_of_step_[i])].data());
      } else if (s.rotation == StepKind::Static) {
        auto* cost = new ceres::AutoDiffCostFunction<StaticResidual, 3, 6, 3, 3, 3, 4>(new StaticResidual{s.readings[k], w});
        id = P.AddResidualBlock(cost, lf, common[0], common[1], common[2], common[3], p_.q[i].data());
      } else {
        auto* cost = new ceres::AutoDiffCostFunction<TurnResidual, 3, 6, 3, 3, 3, 1, 2, 2>(new TurnResidual{s.readings[k], w});
        id = P.AddResidualBlock(cost, lf, common[0], common[1], common[2], common[3], &p_.psi[i], p_.start.data(),
                                p_.tilt.data());
      }
      blocks_.push_back({id, {i, k}});
    }
    if (s.rotation == StepKind::Static) P.SetManifold(p_.q[i].data(), new ceres::EigenQuaternionManifold);
  }
  fix_gauges();
}

void GeneralProblem::fix_gauges() {
  auto& P = *problem_;
  if (has_azimuth_) {
    const auto az = rec_.steps_of(StepKind::Azimuth);
    P.SetParameterBlockConstant(&p_.psi[az.front()]);  // ψ_0 = 0 defines the start
    if (!estimate_tilt_) P.SetParameterBlockConstant(p_.tilt.data());
  }
  const std::size_t acc = rec_.accelerometer();
  const auto mags = rec_.magnetometers();
  for (std::size_t k = 0; k < rec_.triads.size(); ++k) {
    if (!scalar_) P.SetParameterBlockConstant(p_.K[k].data());
    else if (k != acc) fix_gauge(p_.K[k].data(), 6, {0});
  }
  // Gravity [0, 0, g]: g free only while the accelerometer's scale is not.
  if (scalar_) P.SetParameterBlockConstant(p_.fields[acc].data());
  else fix_gauge(p_.fields[acc].data(), 3, {0, 1});
  // W's azimuth: the first magnetometer's field has no x component.
  fix_gauge(p_.fields[mags.front()].data(), 3, {0});
  if (!has_azimuth_) fix_gauge(p_.angles[acc].data(), 3, {2});
}

void GeneralProblem::fix_gauge(double* block, int size, const std::vector<int>& components) {
  problem_->SetManifold(block, new ceres::SubsetManifold(size, components));
  fixed_[block] = components;
}

ceres::Solver::Summary GeneralProblem::solve(int max_iterations, SolveStage stage) {
  std::vector<double*> shots;  // each shot's orientation: eliminated first
  for (std::size_t i = 0; i < rec_.steps.size(); ++i) {
    const StepKind r = rec_.steps[i].rotation;
    shots.push_back(r == StepKind::Roll ? &p_.phi[i] : r == StepKind::Static ? p_.q[i].data() : &p_.psi[i]);
  }
  return solve_schur(*problem_, shots, max_iterations, stage);
}

StepNorms GeneralProblem::step_residual_norms() {
  StepNorms out(rec_.steps.size(), std::vector<double>(rec_.triads.size(), 0.0));
  for (const auto& [id, sk] : blocks_) {
    double r[3];
    problem_->EvaluateResidualBlock(id, false, nullptr, r, nullptr);  // without the loss
    out[sk.first][sk.second] = Eigen::Vector3d(r[0], r[1], r[2]).norm();
  }
  return out;
}

std::vector<GeneralProblem::Block> GeneralProblem::blocks() {
  std::vector<Block> out;
  auto& P = *problem_;
  auto add = [&](double* ptr, Quantity q, int owner, int size) {
    if (!P.HasParameterBlock(ptr) || P.IsParameterBlockConstant(ptr)) return;
    std::vector<int> comps;
    for (int c = 0; c < size; ++c) comps.push_back(c);
    if (auto h = fixed_.find(ptr); h != fixed_.end())
      for (auto it = h->second.rbegin(); it != h->second.rend(); ++it) comps.erase(comps.begin() + *it);
    out.push_back({ptr, q, owner, comps});
  };
  for (std::size_t k = 0; k < rec_.triads.size(); ++k) {
    const int owner = static_cast<int>(k);
    add(p_.angles[k].data(), Quantity::Misalignment, owner, 3);
    add(p_.offsets[k].data(), Quantity::Offset, owner, 3);
    add(p_.K[k].data(), Quantity::Scalar, owner, 6);
    add(p_.fields[k].data(), Quantity::Field, owner, 3);
  }
  for (std::size_t g = 0; g < p_.pointing.size(); ++g) add(p_.pointing[g].data(), Quantity::Pointing, static_cast<int>(g), 2);
  add(p_.start.data(), Quantity::TurnStart, -1, 2);
  add(p_.tilt.data(), Quantity::TurntableTilt, -1, 2);
  for (std::size_t i = 0; i < rec_.steps.size(); ++i) {
    const StepKind r = rec_.steps[i].rotation;
    const int owner = static_cast<int>(i);
    if (r == StepKind::Roll) add(&p_.phi[i], Quantity::StepAngle, owner, 1);
    else if (r == StepKind::Static) add(p_.q[i].data(), Quantity::StepOrientation, owner, 3);
    else add(&p_.psi[i], Quantity::StepAngle, owner, 1);
  }
  return out;
}

std::size_t GeneralProblem::num_parameters() {
  std::size_t n = 0;
  for (const auto& b : blocks()) n += b.components.size();
  return n;
}

std::vector<ParameterBlock> GeneralProblem::free_blocks() {
  std::vector<ParameterBlock> out;
  for (const auto& b : blocks()) {
    ParameterBlock pb{b.ptr, {}};
    for (int c : b.components) {
      const ParameterId id{b.quantity, b.owner, c};
      pb.columns.push_back({id, parameter_label(id, rec_)});
    }
    out.push_back(std::move(pb));
  }
  return out;
}

}  // namespace hddcal::detail
