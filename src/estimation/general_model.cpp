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
                               const GeneralParameters& start, const std::vector<double>& sigma,
                               const GeneralConfig& config)
    : rec_(rec), p_(start), sigma_(sigma), config_(config) {
  const std::size_t nt = rec.triads.size(), ns = rec.steps.size();
  if (p_.K.size() != nt || p_.angles.size() != nt || p_.offsets.size() != nt || p_.fields.size() != nt ||
      p_.phi.size() != ns || p_.q.size() != ns || p_.psi.size() != ns || sigma.size() != nt || group_of_step.size() != ns)
    throw ArgumentError("general model: parameter sizes do not match the recording");
  ceres::Problem::Options po;
  po.enable_fast_removal = false;
  problem_ = std::make_unique<ceres::Problem>(po);
  auto& P = *problem_;
  const double huber = config.huber_sigma;
  std::vector<int> az_steps;
  for (std::size_t i = 0; i < ns; ++i) {
    const Step& s = rec.steps[i];
    for (std::size_t k = 0; k < nt; ++k) {
      ceres::LossFunction* loss = block_loss(huber, !config.rejected.empty() && config.rejected[i][k]);
      double* common[] = {p_.K[k].data(), p_.angles[k].data(), p_.offsets[k].data(), p_.fields[k].data()};
      const double w = 1.0 / sigma[k];
      ceres::ResidualBlockId id = nullptr;
      if (s.rotation == Rotation::Roll) {
        auto* cost = new ceres::AutoDiffCostFunction<GroupRollResidual, 3, 6, 3, 3, 3, 1, 2>(
            new GroupRollResidual{s.readings[k], w});
        id = P.AddResidualBlock(cost, loss, common[0], common[1], common[2], common[3], &p_.phi[i],
                                p_.pointing[static_cast<std::size_t>(group_of_step[i])].data());
      } else if (s.rotation == Rotation::Static) {
        auto* cost = new ceres::AutoDiffCostFunction<StaticResidual, 3, 6, 3, 3, 3, 4>(new StaticResidual{s.readings[k], w});
        id = P.AddResidualBlock(cost, loss, common[0], common[1], common[2], common[3], p_.q[i].data());
      } else {
        auto* cost = new ceres::AutoDiffCostFunction<TurnResidual, 3, 6, 3, 3, 3, 1, 2, 2>(new TurnResidual{s.readings[k], w});
        id = P.AddResidualBlock(cost, loss, common[0], common[1], common[2], common[3], &p_.psi[i], p_.start.data(),
                                p_.tilt.data());
        if (k == 0) az_steps.push_back(static_cast<int>(i));
      }
      blocks_.push_back({id, {i, k}});
    }
    if (s.rotation == Rotation::Static) P.SetManifold(p_.q[i].data(), new ceres::EigenQuaternionManifold);
  }
  has_azimuth_ = !az_steps.empty();
  if (has_azimuth_) {
    P.SetParameterBlockConstant(&p_.psi[static_cast<std::size_t>(az_steps.front())]);  // ψ_0 = 0 defines the start
    if (!config.estimate_tilt) P.SetParameterBlockConstant(p_.tilt.data());
  }
  const std::size_t acc = rec.accelerometer();
  const auto mags = rec.magnetometers();
  for (std::size_t k = 0; k < nt; ++k) {
    if (!config.scalar) P.SetParameterBlockConstant(p_.K[k].data());
    else if (k != acc) hold(p_.K[k].data(), 6, {0});
  }
  // Gravity [0, 0, g]: g free only while the accelerometer's scale is not.
  if (config.scalar) P.SetParameterBlockConstant(p_.fields[acc].data());
  else hold(p_.fields[acc].data(), 3, {0, 1});
  // W's azimuth: the first magnetometer's field has no x component.
  hold(p_.fields[mags.front()].data(), 3, {0});
  if (!has_azimuth_) hold(p_.angles[acc].data(), 3, {2});
}

void GeneralProblem::hold(double* block, int size, const std::vector<int>& components) {
  problem_->SetManifold(block, new ceres::SubsetManifold(size, components));
  held_[block] = components;
}

ceres::Solver::Summary GeneralProblem::solve(int max_iterations) {
  std::vector<double*> shots;  // each shot's orientation: eliminated first
  for (std::size_t i = 0; i < rec_.steps.size(); ++i) {
    const Rotation r = rec_.steps[i].rotation;
    shots.push_back(r == Rotation::Roll ? &p_.phi[i] : r == Rotation::Static ? p_.q[i].data() : &p_.psi[i]);
  }
  return solve_schur(*problem_, shots, max_iterations);
}

std::vector<std::vector<double>> GeneralProblem::step_residual_norms() {
  std::vector<std::vector<double>> out(rec_.steps.size(), std::vector<double>(rec_.triads.size(), 0.0));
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
  auto add = [&](double* ptr, const std::string& name, std::vector<std::string> comps) {
    if (!P.HasParameterBlock(ptr) || P.IsParameterBlockConstant(ptr)) return;
    const int size = P.ParameterBlockTangentSize(ptr);
    if (auto h = held_.find(ptr); h != held_.end())
      for (auto it = h->second.rbegin(); it != h->second.rend(); ++it) comps.erase(comps.begin() + *it);
    out.push_back({ptr, size, name, comps});
  };
  for (std::size_t k = 0; k < rec_.triads.size(); ++k) {
    const std::string& n = rec_.triads[k].name;
    add(p_.angles[k].data(), n + " misalignment", {"azimuth", "pitch", "roll"});
    add(p_.offsets[k].data(), n + " offset", {"x", "y", "z"});
    add(p_.K[k].data(), n + " scalar", {"k0", "k1", "k2", "k3", "k4", "k5"});
    add(p_.fields[k].data(), n + " field", {"x", "y", "z"});
  }
  for (std::size_t g = 0; g < p_.pointing.size(); ++g) add(p_.pointing[g].data(), fmt::format("roll group {} pointing", g), {"inclination", "azimuth"});
  add(p_.start.data(), "azimuth turn start", {"pitch", "azimuth"});
  add(p_.tilt.data(), "turntable tilt", {"x", "y"});
  for (std::size_t i = 0; i < rec_.steps.size(); ++i) {
    const Step& s = rec_.steps[i];
    const std::string label = fmt::format("{}{}{} step {}", to_string(s.rotation), s.group.empty() ? "" : " ", s.group, s.index);
    if (s.rotation == Rotation::Roll) add(&p_.phi[i], label + " angle", {"angle"});
    else if (s.rotation == Rotation::Static) add(p_.q[i].data(), label + " orientation", {"a", "b", "c"});
    else add(&p_.psi[i], label + " angle", {"angle"});
  }
  return out;
}

std::size_t GeneralProblem::num_parameters() {
  std::size_t n = 0;
  for (const auto& b : blocks()) n += static_cast<std::size_t>(b.tangent_size);
  return n;
}

Eigen::MatrixXd GeneralProblem::jacobian(std::vector<std::string>* names) {
  const auto bl = blocks();
  std::vector<double*> ptrs;
  if (names) names->clear();
  for (const auto& b : bl) {
    ptrs.push_back(b.ptr);
    if (names)
      for (const auto& c : b.components) names->push_back(b.name + " (" + c + ")");
  }
  return dense_jacobian(*problem_, ptrs);
}

}  // namespace hddcal::detail
