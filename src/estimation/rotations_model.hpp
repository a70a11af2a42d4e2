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
#include <string>
#include <vector>

#include "estimation/robust_fit.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/core/sensor_model.hpp"
#include "hddcal/estimation/ml_calibrator.hpp"

namespace hddcal::detail {

/// Roll step: r = (m_measured − C(γ,δ,ε) Tx(φ) f − o) / σ.
struct RollResidual {
  Eigen::Vector3d measured;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* phi, const T* angles, const T* offset, const T* field, T* r) const {
    const Vector3<T> m = sensor_reading(angles, offset, roll_field_H(phi[0], Vector3<T>(field[0], field[1], field[2])));
    for (int a = 0; a < 3; ++a) r[a] = (T(measured[a]) - m[a]) * inv_sigma;
    return true;
  }
};

/// Azimuth step on a turntable whose axis is tilted by Θ = Tx(τx) Ty(τy) from the vertical of
/// W, the housing level (in W) at ψ = 0: r = (m_measured − C Θᵀ Tz(ψ) Θ f − o) / σ.
struct AzimuthResidual {
  Eigen::Vector3d measured;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* psi, const T* angles, const T* offset, const T* field, const T* tilt,
                  T* r) const {
    const Vector3<T> m = sensor_reading(
        angles, offset, azimuth_field_H(psi[0], tilt[0], tilt[1], Vector3<T>(field[0], field[1], field[2])));
    for (int a = 0; a < 3; ++a) r[a] = (T(measured[a]) - m[a]) * inv_sigma;
    return true;
  }
};

class RotationsProblem final : public FitProblem {
 public:
  /// The recording's roll and azimuth steps (one roll group, no static shots), from `start`.
  RotationsProblem(const Recording& rec, const MlParameters& start, bool estimate_tilt);

  void build(const std::vector<double>& sigma, const LossSettings& loss) override;
  ceres::Solver::Summary solve(int max_iterations, bool coarse) override;
  StepNorms step_residual_norms() override;
  std::size_t num_residuals() const override { return static_cast<std::size_t>(problem_->NumResiduals()); }
  std::size_t num_parameters() override;
  std::vector<ParameterBlock> free_blocks() override;
  ceres::Problem& problem() override { return *problem_; }

  MlParameters parameters() const;
  /// Unweighted RMS residual per triad (unit).
  std::vector<double> rms_per_triad();

 private:
  struct Block {
    double* ptr;
    int size;  // tangent size
    Quantity quantity;
    int owner;
  };
  /// Every free block in the covariance's column order: per triad misalignment, offset and
  /// field (gravity: its magnitude only), the tilt, then the step angles.
  std::vector<Block> ordered_blocks();

  const Recording& rec_;
  std::vector<std::size_t> roll_idx_, az_idx_;
  bool estimate_tilt_;
  // Storage (stable addresses; sized once in the constructor).
  std::vector<std::array<double, 3>> angles_, offsets_, fields_;
  std::vector<double> roll_, azimuth_;
  std::array<double, 2> tilt_{0.0, 0.0};
  std::vector<double> sigma_;
  std::unique_ptr<ceres::Problem> problem_;
  std::vector<ceres::ResidualBlockId> blocks_;
  std::vector<std::pair<std::size_t, std::size_t>> block_step_;  // block → (step, triad)
};

}  // namespace hddcal::detail
