// Private: the rotations model (the paper's procedure: a level roll turn and an azimuth turn)
// as a FitProblem, shared by the ml estimator and the Cramér–Rao bound.
//
//   roll step i:     m_k,i = C_k Tx(φ_i) f_k + o_k
//   azimuth step j:  m_k,j = C_k Θᵀ Tz(ψ_j) Θ f_k + o_k,   Θ = Tx(τx) Ty(τy)
//
// f_acc = [0, 0, g]; f_k free per magnetometer (pointing error and gradient absorbed).
#pragma once

#include <ceres/ceres.h>

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "estimation/robust_fit.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/core/sensor_model.hpp"
#include "estimation/estimators.hpp"

namespace hddcal::detail {

/// One triad's parameters in the rotations model, packed in one block (fewer blocks per
/// residual keep the solver's bookkeeping and the Schur elimination small):
/// [γ, δ, ε (rad), o (unit, 3), f_W (unit, 3)].
constexpr int kTriadBlockSize = 9;
constexpr int kTriadAngles = 0, kTriadOffset = 3, kTriadField = 6;

/// A triad's misalignment C = Tz(γ) Ty(δ) Tx(ε) and its derivatives at one parameter point.
struct MisalignmentJacobian {
  std::array<double, 3> angles{};  ///< [γ, δ, ε] (rad) they were computed at
  Eigen::Matrix3d C;
  std::array<Eigen::Matrix3d, 3> dC;  ///< ∂C/∂γ = dTz Ty Tx, ∂C/∂δ = Tz dTy Tx, ∂C/∂ε = Tz Ty dTx
  explicit MisalignmentJacobian(const double* gde = nullptr);
  bool computed_at(const double* gde) const { return gde[0] == angles[0] && gde[1] == angles[1] && gde[2] == angles[2]; }
};

/// The turntable's tilt Θ = Tx(τx) Ty(τy) and its derivatives at one parameter point.
struct TiltJacobian {
  std::array<double, 2> tau{};  ///< [τx, τy] (rad) they were computed at
  Eigen::Matrix3d theta;
  std::array<Eigen::Matrix3d, 2> dtheta;  ///< ∂Θ/∂τx = dTx Ty, ∂Θ/∂τy = Tx dTy
  explicit TiltJacobian(const double* t = nullptr);
};

/// An azimuth step's rotation A = Θᵀ Tz(ψ) Θ of W into H and its derivatives at one point.
struct AzimuthStepJacobian {
  double psi = 0.0;                ///< ψ (rad) it was computed at
  std::array<double, 2> tau{};     ///< [τx, τy] (rad) it was computed at
  Eigen::Matrix3d A;
  Eigen::Matrix3d dA_dpsi;                ///< Θᵀ dTz Θ
  std::array<Eigen::Matrix3d, 2> dA_dtau;  ///< ∂Θᵀ Tz Θ + Θᵀ Tz ∂Θ
  AzimuthStepJacobian(double psi, const TiltJacobian& tilt);
  AzimuthStepJacobian(double psi, const double* tau) : AzimuthStepJacobian(psi, TiltJacobian(tau)) {}
  bool computed_at(double p, const double* t) const { return p == psi && t[0] == tau[0] && t[1] == tau[1]; }
};

/// What every residual of one evaluation point shares, computed once per point before the
/// residuals are (ceres::EvaluationCallback): each triad's MisalignmentJacobian and each
/// azimuth step's AzimuthStepJacobian.
/// The costs use them only when they were computed at the parameters they are given, and
/// compute their own otherwise, so an evaluation outside the solver stays right.
class SharedRotations final : public ceres::EvaluationCallback {
 public:
  /// `triads`, `azimuth` (step angles) and `tilt`: the model's parameter storage (stable
  /// addresses, sizes fixed).
  SharedRotations(const std::vector<std::array<double, kTriadBlockSize>>& triads, const std::vector<double>& azimuth,
                  const std::array<double, 2>& tilt);
  void PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) override;
  /// Recomputes everything at the current parameter values.
  void update();
  const MisalignmentJacobian& triad(std::size_t k) const { return triad_[k]; }
  const AzimuthStepJacobian& azimuth_step(std::size_t s) const { return azimuth_step_[s]; }

 private:
  const std::vector<std::array<double, kTriadBlockSize>>& triads_;
  const std::vector<double>& azimuth_;
  const std::array<double, 2>& tilt_;
  std::vector<MisalignmentJacobian> triad_;
  std::vector<AzimuthStepJacobian> azimuth_step_;
};

/// A reading m = C(γ, δ, ε) A f_W + o of one triad at one step, where A is the step's rotation
/// of the site frame into H; `triad` the packed block, `M` its C at these parameters. Sets
/// r = (m_measured − m)·w and, where `J_triad` (3 × 9, row-major) is given, ∂r/∂triad:
///   ∂m/∂(γ, δ, ε) = (∂C/∂·) A f_W,  ∂m/∂o = I,  ∂m/∂f_W = C A.
void triad_residual(const Eigen::Vector3d& measured, double w, const double* triad, const MisalignmentJacobian& M,
                    const Eigen::Matrix3d& A, double* r, double* J_triad);

/// Roll step (analytic derivatives): r = (m_measured − C(γ,δ,ε) Tx(φ) f_W − o) / σ, with
/// ∂m/∂φ = C dTx(φ) f_W. Parameters: φ (rad), the triad's packed block.
class RollCost final : public ceres::SizedCostFunction<3, 1, kTriadBlockSize> {
 public:
  /// `inv_sigma`: 1/σ of the triad (1/unit), read at every evaluation; `shared`: its C.
  RollCost(const Eigen::Vector3d& measured, const double* inv_sigma, const MisalignmentJacobian* shared)
      : measured_(measured), w_(inv_sigma), shared_(shared) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Eigen::Vector3d measured_;
  const double* w_;
  const MisalignmentJacobian* shared_;
};

/// Azimuth step on a turntable whose axis is tilted by Θ = Tx(τx) Ty(τy) from the vertical of
/// W, the housing level (in W) at ψ = 0 (analytic derivatives):
/// r = (m_measured − C A f_W − o) / σ with A = Θᵀ Tz(ψ) Θ (AzimuthStepJacobian).
/// Parameters: ψ (rad), the triad's packed block, τ (rad, 2).
class AzimuthCost final : public ceres::SizedCostFunction<3, 1, kTriadBlockSize, 2> {
 public:
  /// As RollCost; `shared_step`: the step's A.
  AzimuthCost(const Eigen::Vector3d& measured, const double* inv_sigma, const MisalignmentJacobian* shared,
              const AzimuthStepJacobian* shared_step)
      : measured_(measured), w_(inv_sigma), shared_(shared), shared_step_(shared_step) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Eigen::Vector3d measured_;
  const double* w_;
  const MisalignmentJacobian* shared_;
  const AzimuthStepJacobian* shared_step_;
};

/// The start of a fit of `rec`'s turns: misalignments and offsets 0, the step angles from the
/// recording (coverage.hpp, initial_step_angles), gravity [0, 0, median |m_acc|] and each
/// magnetometer's field its first roll reading turned back by that step's angle.
MlParameters initial_parameters(const Recording& rec);

class RotationsProblem final : public FitProblem {
 public:
  /// The recording's roll and azimuth steps (one roll group, no static shots), from `start`.
  RotationsProblem(const Recording& rec, const MlParameters& start, bool estimate_tilt);

  void build(const std::vector<double>& sigma, const LossSettings& loss) override;
  ceres::Solver::Summary solve(int max_iterations, SolveStage stage) override;
  StepNorms step_residual_norms() override;
  std::size_t num_residuals() const override { return static_cast<std::size_t>(problem_->NumResiduals()); }
  std::size_t num_parameters() override;
  std::vector<ParameterBlock> free_blocks() override;
  ceres::Problem& problem() override { return *problem_; }

  MlParameters parameters() const;
  /// Unweighted RMS residual per triad (unit).
  std::vector<double> rms_per_triad();

 private:

  const Recording& rec_;
  std::vector<std::size_t> roll_idx_, az_idx_;
  bool estimate_tilt_;
  // Storage (stable addresses; sized once in the constructor).
  std::vector<std::array<double, kTriadBlockSize>> triads_;
  std::vector<double> roll_, azimuth_;
  std::array<double, 2> tilt_{0.0, 0.0};
  std::vector<double> sigma_;
  std::vector<double> inv_sigma_;  // 1/σ per triad, read by the costs (sized once)
  std::unique_ptr<SharedRotations> shared_;  // before problem_, which uses it
  std::unique_ptr<ceres::Problem> problem_;
  std::vector<ceres::LossFunctionWrapper*> losses_;  // one per block, owned by problem_
  // Each block's cost (owned by problem_) and parameters, to evaluate it without the problem.
  std::vector<std::pair<const ceres::CostFunction*, std::vector<double*>>> costs_;
  std::vector<std::pair<std::size_t, std::size_t>> block_step_;  // block → (step, triad)
  std::optional<StepNorms> norms_;  // at the current parameters and σ; reset by build and solve
};

}  // namespace hddcal::detail
