// Private: the general model (docs/model.md) as a Ceres problem. Every shot of the recording is an
// orientation R_i of the housing in W (f_H = R_i f_W), parametrised by what the procedure
// shares between shots:
//
//   roll group g:  R_i = Tx(φ_i) Ty(θ_g) Tz(ψ_g)       one pointing (θ_g, ψ_g) per group
//   static shot:   R_i = R(q_i)                         a free rotation (unit quaternion)
//   azimuth turn:  R_i = Θᵀ Tz(ψ_i) Θ Ty(θ_a) Tz(ψ_a)   the housing at roll 0 at the start
//
// and each triad k reads m = K_k C_k R_i f_k + o_k (sensor_model.hpp), with f_acc = [0,0,g]
// and f_mag1 = [0, b_y, b_z] (W's azimuth is magnetic West's); other magnetometers' fields
// are free. Gauges: K_mag(0,0) = 1 (a magnetometer's absolute scale needs a known field),
// g fixed when K_acc is estimated, ψ_0 = 0 of the azimuth turn, and without an azimuth turn
// ε_acc = 0 (no position of known roll).
//
// Where asked (static_offset), a triad's static shots have an offset of their own, apart from
// the turns' o_k (which the calibration reports): a field that turns with the unit in one phase
// only (a magnetised part of a fixture) or an offset that moved between the phases.
#pragma once

#include <ceres/ceres.h>

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "estimation/robust_fit.hpp"
#include "hddcal/estimation/ml_calibrator.hpp"
#include "hddcal/core/nonlinearity.hpp"
#include "hddcal/core/sensor_model.hpp"

namespace hddcal::detail {

struct GeneralParameters {
  std::vector<std::array<double, 6>> K;  ///< per triad, scalar matrix entries
  std::vector<std::array<double, 3>> angles, offsets, fields;
  std::vector<std::array<double, 2>> pointing;  ///< per roll group: θ, ψ
  std::vector<double> phi;                      ///< per step: roll angle (roll steps)
  std::vector<std::array<double, 4>> q;         ///< per step: quaternion x, y, z, w (static steps)
  std::vector<double> psi;                      ///< per step: azimuth angle (azimuth steps)
  std::array<double, 2> start{0.0, 0.0};        ///< azimuth turn start: θ_a, ψ_a
  std::array<double, 2> tilt{0.0, 0.0};
  /// Per triad the non-linearity's coefficients (core/nonlinearity.hpp) and its field scale s
  /// (unit); used only by non-linear triads.
  std::vector<std::array<double, kNonlinearTerms>> nl;
  std::vector<double> nl_scale;
  /// Per triad the static shots' own offset (unit); used only by triads with static_offset.
  /// Empty: the turns' offsets.
  std::vector<std::array<double, 3>> static_offsets;
};

/// The general model over one recording, its parameters held between builds.
class GeneralProblem final : public FitProblem {
 public:
  /// `group_of_step`: per step, its roll group's index (roll steps) or −1. `scalar`: estimate
  /// each triad's K (else K = I, held). `estimate_tilt`: the turntable tilt, with an azimuth turn.
  /// `nonlinear_shape`: per triad the terms of its non-linearity (empty: all linear).
  /// `static_offset`: per triad whether its static shots have an offset of their own (empty:
  /// none; ignored without both static shots and turns).
  GeneralProblem(const Recording& rec, const std::vector<int>& group_of_step, const GeneralParameters& start,
                 bool scalar, bool estimate_tilt, std::vector<NonlinearShape> nonlinear_shape = {},
                 std::vector<bool> static_offset = {});

  void build(const std::vector<double>& sigma, const LossSettings& loss) override;
  ceres::Solver::Summary solve(int max_iterations, SolveStage stage) override;
  StepNorms step_residual_norms() override;
  std::size_t num_residuals() const override { return static_cast<std::size_t>(problem_->NumResiduals()); }
  std::size_t num_parameters() override;
  std::vector<ParameterBlock> free_blocks() override;
  ceres::Problem& problem() override { return *problem_; }

  const GeneralParameters& parameters() const { return p_; }
  bool has_azimuth() const { return has_azimuth_; }
  bool scalar() const { return scalar_; }
  /// Triad k's non-linear terms.
  NonlinearShape nonlinear_shape(std::size_t k) const { return k < shape_.size() ? shape_[k] : NonlinearShape{}; }
  /// True when triad k's static shots have an offset of their own.
  bool static_offset(std::size_t k) const { return k < static_offset_.size() && static_offset_[k]; }

 private:
  struct Block {
    double* ptr;
    Quantity quantity;
    int owner;
    std::vector<int> components;  ///< the free components, one per tangent column
  };
  /// Every free parameter block, in the covariance's column order.
  std::vector<Block> blocks();
  /// Holds `components` of a block constant: a gauge, remembered for the column names.
  void fix_gauge(double* block, int size, const std::vector<int>& components);
  /// The gauges of the model (file comment).
  void fix_gauges();
  /// A triad without an offset of its static shots' own keeps them at the turns' offset, so
  /// that a later fit that gives it one starts there.
  void follow_offsets();

  const Recording& rec_;
  std::vector<int> group_of_step_;
  GeneralParameters p_;
  bool scalar_, estimate_tilt_;
  std::vector<NonlinearShape> shape_;
  std::vector<bool> static_offset_;
  bool has_azimuth_ = false;
  std::unique_ptr<ceres::Problem> problem_;
  std::map<const double*, std::vector<int>> fixed_;
  std::vector<std::pair<ceres::ResidualBlockId, std::pair<std::size_t, std::size_t>>> blocks_;  // (step, triad)
};

}  // namespace hddcal::detail
