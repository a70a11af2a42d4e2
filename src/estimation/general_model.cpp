#include "estimation/general_model.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>

#include "hddcal/core/errors.hpp"
#include "hddcal/procedure/coverage.hpp"
#include "estimation/solver.hpp"
#include "estimation/robust_fit.hpp"

namespace hddcal::detail {
namespace {

/// A triad's non-linearity in a residual: its terms and field scale (unit).
struct Linearity {
  NonlinearShape shape;
  double scale = 1.0;
};

/// r = (m_measured − (K C R f + o)) / σ for an orientation R of the housing in W; with a
/// non-linearity `nl` (coefficients, core/nonlinearity.hpp) r = (u(m_measured − o) − K C R f) / σ,
/// u the linearised reading.
template <typename T>
void whitened(const Eigen::Vector3d& measured, double inv_sigma, const T* K, const T* angles, const T* offset,
              const T* field, const Matrix3<T>& R, const T* nl, const Linearity& lin, T* r) {
  const Vector3<T> f_H = R * Vector3<T>(field[0], field[1], field[2]);
  if (!nl) {
    const Vector3<T> m = sensor_reading(K, angles, offset, f_H);
    for (int a = 0; a < 3; ++a) r[a] = (T(measured[a]) - m[a]) * inv_sigma;
    return;
  }
  const Vector3<T> v = measured.cast<T>() - Vector3<T>(offset[0], offset[1], offset[2]);
  const Vector3<T> u = linearised_reading(v, nl, lin.shape, lin.scale);
  const Vector3<T> m = scalar_matrix(K) * (misalignment_matrix(angles[0], angles[1], angles[2]) * f_H);
  for (int a = 0; a < 3; ++a) r[a] = (u[a] - m[a]) * inv_sigma;
}

/// Roll step of a group: R = Tx(φ) Ty(θ_g) Tz(ψ_g). The call with `nl` is the non-linear
/// triad's (one more parameter block).
struct GroupRollResidual {
  Eigen::Vector3d measured;
  double inv_sigma;
  Linearity lin;
  template <typename T>
  Matrix3<T> R(const T* phi, const T* pointing) const {
    return Tx(phi[0]) * Ty(pointing[0]) * Tz(pointing[1]);
  }
  template <typename T>
  bool operator()(const T* K, const T* angles, const T* offset, const T* field, const T* phi, const T* pointing,
                  T* r) const {
    whitened<T>(measured, inv_sigma, K, angles, offset, field, R(phi, pointing), nullptr, lin, r);
    return true;
  }
  template <typename T>
  bool operator()(const T* K, const T* angles, const T* offset, const T* field, const T* phi, const T* pointing,
                  const T* nl, T* r) const {
    whitened<T>(measured, inv_sigma, K, angles, offset, field, R(phi, pointing), nl, lin, r);
    return true;
  }
};

/// Static shot: R = R(q), q = [x, y, z, w] (Eigen's storage order).
struct StaticResidual {
  Eigen::Vector3d measured;
  double inv_sigma;
  Linearity lin;
  template <typename T>
  static Matrix3<T> R(const T* q) {
    return Eigen::Quaternion<T>(q[3], q[0], q[1], q[2]).toRotationMatrix();
  }
  template <typename T>
  bool operator()(const T* K, const T* angles, const T* offset, const T* field, const T* q, T* r) const {
    whitened<T>(measured, inv_sigma, K, angles, offset, field, R(q), nullptr, lin, r);
    return true;
  }
  template <typename T>
  bool operator()(const T* K, const T* angles, const T* offset, const T* field, const T* q, const T* nl, T* r) const {
    whitened<T>(measured, inv_sigma, K, angles, offset, field, R(q), nl, lin, r);
    return true;
  }
};

/// Azimuth step: R = Θᵀ Tz(ψ) Θ Ty(θ_a) Tz(ψ_a), Θ = Tx(τx) Ty(τy).
struct TurnResidual {
  Eigen::Vector3d measured;
  double inv_sigma;
  Linearity lin;
  template <typename T>
  static Matrix3<T> R(const T* psi, const T* start, const T* tilt) {
    const Matrix3<T> theta = Tx(tilt[0]) * Ty(tilt[1]);
    return theta.transpose() * Tz(psi[0]) * theta * Ty(start[0]) * Tz(start[1]);
  }
  template <typename T>
  bool operator()(const T* K, const T* angles, const T* offset, const T* field, const T* psi, const T* start,
                  const T* tilt, T* r) const {
    whitened<T>(measured, inv_sigma, K, angles, offset, field, R(psi, start, tilt), nullptr, lin, r);
    return true;
  }
  template <typename T>
  bool operator()(const T* K, const T* angles, const T* offset, const T* field, const T* psi, const T* start,
                  const T* tilt, const T* nl, T* r) const {
    whitened<T>(measured, inv_sigma, K, angles, offset, field, R(psi, start, tilt), nl, lin, r);
    return true;
  }
};

}  // namespace

GeneralProblem::GeneralProblem(const Recording& rec, const std::vector<int>& group_of_step,
                               const GeneralParameters& start, bool scalar, bool estimate_tilt,
                               std::vector<NonlinearShape> nonlinear_shape, std::vector<bool> static_offset)
    : rec_(rec),
      group_of_step_(group_of_step),
      p_(start),
      scalar_(scalar),
      estimate_tilt_(estimate_tilt),
      shape_(std::move(nonlinear_shape)),
      static_offset_(std::move(static_offset)) {
  const std::size_t nt = rec.triads.size(), ns = rec.steps.size();
  if (p_.K.size() != nt || p_.angles.size() != nt || p_.offsets.size() != nt || p_.fields.size() != nt ||
      p_.phi.size() != ns || p_.q.size() != ns || p_.psi.size() != ns || group_of_step.size() != ns)
    throw ArgumentError("general model: parameter sizes do not match the recording");
  p_.nl.resize(nt, {});
  p_.nl_scale.resize(nt, 1.0);
  // An offset of the static shots' own needs static shots and turns.
  if (!has_static_shots(rec) ||
      std::all_of(rec.steps.begin(), rec.steps.end(), [](const Step& s) { return s.rotation == StepKind::Static; }))
    static_offset_.clear();
  p_.static_offsets.resize(nt);
  follow_offsets();
  if (!shape_.empty() && shape_.size() != nt) throw ArgumentError("general model: one non-linearity per triad");
  for (const NonlinearShape& sh : shape_)
    if (sh.degree < 1 || sh.degree > kMaxNonlinearDegree || sh.cross < 0 || sh.cross > 2)
      throw ArgumentError("general model: a non-linearity of degree 1 … kMaxNonlinearDegree and cross-coupling 0, 1 or 2");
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
      double* offset = s.rotation == StepKind::Static && static_offset(k) ? p_.static_offsets[k].data() : p_.offsets[k].data();
      double* common[] = {p_.K[k].data(), p_.angles[k].data(), offset, p_.fields[k].data()};
      const double w = 1.0 / sigma[k];
      ceres::ResidualBlockId id = nullptr;
      const Linearity lin{nonlinear_shape(k), p_.nl_scale[k]};
      double* nl = lin.shape.linear() ? nullptr : p_.nl[k].data();
      if (s.rotation == StepKind::Roll) {
        auto* f = new GroupRollResidual{s.readings[k], w, lin};
        double* pointing = p_.pointing[static_cast<std::size_t>(group_of_step_[i])].data();
        id = nl ? P.AddResidualBlock(new ceres::AutoDiffCostFunction<GroupRollResidual, 3, 6, 3, 3, 3, 1, 2, kNonlinearTerms>(f),
                                     lf, common[0], common[1], common[2], common[3], &p_.phi[i], pointing, nl)
                : P.AddResidualBlock(new ceres::AutoDiffCostFunction<GroupRollResidual, 3, 6, 3, 3, 3, 1, 2>(f), lf,
                                     common[0], common[1], common[2], common[3], &p_.phi[i], pointing);
      } else if (s.rotation == StepKind::Static) {
        auto* f = new StaticResidual{s.readings[k], w, lin};
        id = nl ? P.AddResidualBlock(new ceres::AutoDiffCostFunction<StaticResidual, 3, 6, 3, 3, 3, 4, kNonlinearTerms>(f),
                                     lf, common[0], common[1], common[2], common[3], p_.q[i].data(), nl)
                : P.AddResidualBlock(new ceres::AutoDiffCostFunction<StaticResidual, 3, 6, 3, 3, 3, 4>(f), lf,
                                     common[0], common[1], common[2], common[3], p_.q[i].data());
      } else {
        auto* f = new TurnResidual{s.readings[k], w, lin};
        id = nl ? P.AddResidualBlock(
                      new ceres::AutoDiffCostFunction<TurnResidual, 3, 6, 3, 3, 3, 1, 2, 2, kNonlinearTerms>(f), lf,
                      common[0], common[1], common[2], common[3], &p_.psi[i], p_.start.data(), p_.tilt.data(), nl)
                : P.AddResidualBlock(new ceres::AutoDiffCostFunction<TurnResidual, 3, 6, 3, 3, 3, 1, 2, 2>(f), lf,
                                     common[0], common[1], common[2], common[3], &p_.psi[i], p_.start.data(),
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
  // A non-linear triad's coefficients of terms it does not have are 0.
  for (std::size_t k = 0; k < rec_.triads.size(); ++k)
    if (const NonlinearShape sh = nonlinear_shape(k); !sh.linear()) {
      std::vector<int> unused;
      for (int axis = 0; axis < 3; ++axis) {
        for (int n = sh.degree + 1; n <= kMaxNonlinearDegree; ++n) unused.push_back(nonlinear_index(axis, n));
        if (sh.cross == 0) unused.push_back(cross_index(axis));
      }
      std::sort(unused.begin(), unused.end());
      if (!unused.empty()) fix_gauge(p_.nl[k].data(), kNonlinearTerms, unused);
    }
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
  const ceres::Solver::Summary summary = solve_schur(*problem_, shots, max_iterations, stage, stop);
  follow_offsets();
  return summary;
}

void GeneralProblem::follow_offsets() {
  for (std::size_t k = 0; k < p_.offsets.size(); ++k)
    if (!static_offset(k)) p_.static_offsets[k] = p_.offsets[k];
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
    if (static_offset(k)) add(p_.static_offsets[k].data(), Quantity::StaticOffset, owner, 3);
    add(p_.K[k].data(), Quantity::Scalar, owner, 6);
    add(p_.fields[k].data(), Quantity::Field, owner, 3);
    if (!nonlinear_shape(k).linear()) add(p_.nl[k].data(), Quantity::Nonlinearity, owner, kNonlinearTerms);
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
