// Private: the ml model as a Ceres problem, shared by the estimator and the Cramér–Rao bound.
#pragma once

#include <ceres/ceres.h>

#include <memory>
#include <string>
#include <vector>

#include "hddcal/estimation/ml_calibrator.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/core/sensor_model.hpp"

namespace hddcal::detail {

/// Roll step: m = C(γ,δ,ε) Tx(φ) f + o,  residual r = (m_measured − m) / σ.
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
/// W, the housing level (in W) at ψ = 0: m = C Θᵀ Tz(ψ) Θ f + o.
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

/// Parameter storage and the Ceres problem of the ml model over one recording.
class MlProblem {
 public:
  /// `sigma`: noise σ per triad (unit). Roll groups other than one and static steps are
  /// not part of this model.
  MlProblem(const Recording& rec, const MlParameters& start, const std::vector<double>& sigma,
            bool estimate_tilt, double huber_sigma = 0.0, const std::vector<std::vector<bool>>& rejected = {});

  ceres::Problem& problem() { return *problem_; }
  /// Solves in place; returns the Ceres summary.
  ceres::Solver::Summary solve(int max_iterations);
  MlParameters parameters() const;

  /// Whitened residuals per triad (3 per step), sum of squares.
  std::vector<double> weighted_ssr_per_triad();
  /// Unweighted RMS residual per triad (unit).
  std::vector<double> rms_per_triad();
  /// Per step and triad the weighted residual norm, for outlier flags: [step][triad].
  std::vector<std::vector<double>> step_residual_norms();

  /// Dense Jacobian of the whitened residuals in the tangent space, and a name per column.
  Eigen::MatrixXd jacobian(std::vector<std::string>* column_names = nullptr);
  /// Column ranges of the angle blocks [γ, δ, ε] of each triad in jacobian().
  std::vector<int> angle_columns() const;

  std::size_t num_residuals() const { return static_cast<std::size_t>(problem_->NumResiduals()); }
  /// Free parameters (tangent space; constant blocks excluded).
  std::size_t num_parameters() const;

  // Storage (stable addresses; sized once in the constructor).
  std::vector<std::array<double, 3>> angles, offsets, fields;
  std::vector<double> roll, azimuth;
  std::array<double, 2> tilt{0.0, 0.0};

 private:
  struct BlockInfo {
    double* ptr;
    int size;  // tangent size
    std::string name;
  };
  std::vector<BlockInfo> ordered_blocks() const;

  const Recording& rec_;
  std::vector<std::size_t> roll_idx_, az_idx_;
  std::vector<std::pair<ceres::ResidualBlockId, std::size_t>> blocks_;  // block → triad
  std::vector<std::pair<std::size_t, std::size_t>> block_step_;         // block → (step, triad)
  std::vector<double> sigma_;
  bool estimate_tilt_;
  std::unique_ptr<ceres::Problem> problem_;
};

}  // namespace hddcal::detail
