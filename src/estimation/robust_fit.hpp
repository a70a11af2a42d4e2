// Internal, shared with the layers above (navigation's interference fit; Ceres types, so never
// public): the one robust-fit driver of the ml models, and what it shares around their solves.
//
// A model of the procedure (the rotations model, the general model) is a FitProblem: it holds
// its parameters and builds its Ceres problem from them for a given noise σ per triad and
// robust loss. fit_robustly() runs the same sequence on any of them:
//
//   1. solve with the given σ (or the typical noise), in plain least squares when σ is to be
//      estimated (a threshold in σ units means little before);
//   2. per pass: σ re-estimated from the residuals of the steps within kOutlierSigma, solved
//      again with the Huber loss;
//   3. gross outliers (beyond kRejectSigma at the robust solution) rejected in one more solve.
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hddcal/core/calibration.hpp"
#include "hddcal/core/parameter_id.hpp"
#include "hddcal/core/recording.hpp"
#include "hddcal/estimation/ml_calibrator.hpp"
#include "estimation/solver.hpp"

namespace hddcal::detail {

/// [step][triad]: whitened residual norms |r|/σ (loss not applied).
using StepNorms = std::vector<std::vector<double>>;
/// [step][triad]: true for a block rejected as a gross outlier; empty = none.
using Rejected = std::vector<std::vector<bool>>;

/// A block this far out (|r|/σ) at the robust solution is a gross outlier (a bump, a step not
/// settled), not a tail of the noise or a model error: it is rejected in one more solve.
/// Between kOutlierSigma and this a step is flagged but keeps its Huber weight.
constexpr double kRejectSigma = 10.0;
/// Weight left to a rejected block: small but not 0, so that a step's own parameters stay
/// determined.
constexpr double kRejectedWeight = 1e-4;

/// The robust loss of one build of a problem.
struct LossSettings {
  double huber_sigma = 0.0;  ///< Huber threshold on |r|/σ per step and triad; 0 = least squares
  Rejected rejected;         ///< gross outliers, kept at kRejectedWeight
};

/// One column of a model's Jacobian (a tangent-space parameter).
struct Column {
  ParameterId id;
  std::string label;  ///< for people and for error messages
};

/// A parameter's label for people: "mag1 misalignment (roll)", "acc offset (x)", "roll group A
/// pointing (pitch)", "roll step 3 angle", ...
std::string parameter_label(const ParameterId& id, const Recording& rec);
/// The labels of `columns`, in order.
std::vector<std::string> labels(const std::vector<Column>& columns);

/// A parameter block and its free columns.
struct ParameterBlock {
  double* ptr;
  std::vector<Column> columns;
};

/// A model of the procedure as a weighted least-squares problem over its own parameters.
class FitProblem {
 public:
  virtual ~FitProblem() = default;
  /// The caller's stop flag (MlOptions::stop), which every solve polls; set by fit_robustly.
  const std::atomic<bool>* stop = nullptr;
  /// (Re)builds the Ceres problem at the current parameter values, residuals whitened by
  /// `sigma` (per triad, unit), with `loss`.
  virtual void build(const std::vector<double>& sigma, const LossSettings& loss) = 0;
  /// Solves the built problem in place (Levenberg–Marquardt, per-shot parameters eliminated);
  /// `stage`: how far (solver.hpp).
  virtual ceres::Solver::Summary solve(int max_iterations, SolveStage stage) = 0;
  /// Per step (Recording::steps) and triad |r|/σ; 0 for steps the model does not use.
  virtual StepNorms step_residual_norms() = 0;
  virtual std::size_t num_residuals() const = 0;
  /// Free parameters (tangent space; gauges and constant blocks excluded).
  virtual std::size_t num_parameters() = 0;
  /// Every free parameter block with its columns (tangent space): the unit's parameters
  /// first, the per-shot ones (is_per_shot) last.
  virtual std::vector<ParameterBlock> free_blocks() = 0;
  /// The built Ceres problem.
  virtual ceres::Problem& problem() = 0;
};

/// The covariance of a model's global (not per-shot) parameters and their columns.
struct GlobalCovariance {
  Eigen::MatrixXd covariance;   ///< (JᵀJ)⁻¹ of the global columns, the shots marginalised
  std::vector<Column> columns;  ///< the global columns, in the covariance's order
  std::size_t num_parameters = 0;  ///< global and per-shot columns
};

/// The Fisher information of `problem` at its parameters with every per-shot block eliminated
/// (Schur complement, shot by shot), inverted with the rank check of covariance_or_throw:
/// time and memory linear in the shots. Throws ObservabilityError naming what the recording
/// cannot determine.
GlobalCovariance global_covariance(FitProblem& problem);

/// A fresh Ceres problem for a FitProblem's build, the old one (if any) released first so that
/// its residual blocks, costs and losses are gone before the new ones are made; `callback`
/// (not owned) computes what the residuals of an evaluation point share.
std::unique_ptr<ceres::Problem> new_problem(std::unique_ptr<ceres::Problem> old,
                                            ceres::EvaluationCallback* callback = nullptr);

/// An estimated σ never drops below this fraction of the typical field (noise-free data would
/// give 0): NoiseGroup::floor_sigma of a triad.
inline constexpr double kSigmaFloorRelative = 1e-9;

/// One group of residuals that share a noise σ (a triad of a procedure, of a survey run).
struct NoiseGroup {
  double given_sigma = 0.0;    ///< > 0: the σ, known and kept; 0: estimated from the residuals
  double typical_sigma = 1.0;  ///< where not given, the first solve's σ (> 0; the group's unit)
  double floor_sigma = 0.0;    ///< an estimate never drops below this (noise-free data would give 0)
};

/// How fit_robustly fits.
struct RobustFitOptions {
  /// One per residual group of the problem, in the order of step_residual_norms' columns.
  std::vector<NoiseGroup> groups;
  /// Huber threshold on |r|/σ per block (default 3: the Gaussian's 99.7 %); 0 = least squares,
  /// and then no rejection of gross outliers either.
  double huber_sigma = 3.0;
  /// Noise re-estimation passes where a σ is to be estimated (default 2; 0 keeps the start).
  int noise_passes = 2;
  /// Levenberg–Marquardt iterations per solve (default 100).
  int max_iterations = 100;
  /// Polled by every solve (not owned; nullptr: none): Interrupted when it turns true.
  const std::atomic<bool>* stop = nullptr;
  /// Throws ArgumentError naming the first option out of range: no groups, a σ not finite or
  /// negative, a typical σ not positive, a threshold negative, passes < 0, iterations < 1.
  void validate() const;
};

/// The noise group of a triad of `kind`: `given_sigma` where > 0 (else estimated), started at the
/// kind's typical noise, floored at kSigmaFloorRelative of its typical field.
NoiseGroup triad_noise_group(TriadKind kind, double given_sigma);

/// A calibration's options for the driver: one group per triad of `rec`, σ given by the
/// options' acc_sigma_mg / mag_sigma_nT, started at the kind's typical noise.
RobustFitOptions robust_fit_options(const Recording& rec, const MlOptions& options);

/// What fit_robustly leaves besides the solved problem (its summary).
struct RobustFit {
  std::vector<double> sigma;  ///< noise σ per triad (unit): given, or estimated
  Rejected rejected;          ///< the blocks rejected in the last solve
  ceres::Solver::Summary summary;  ///< of the last solve
  int iterations = 0;         ///< LM iterations over all solves
};

/// The calibration's account of `fit` on a problem of this size.
inline SolverSummary solver_summary(const RobustFit& fit, std::size_t residuals, std::size_t parameters) {
  return {fit.iterations,         fit.summary.initial_cost, fit.summary.final_cost,
          residuals,              parameters,               fit.summary.termination_type == ceres::CONVERGENCE,
          fit.summary.message};
}

/// Runs the robust-fit sequence (file comment) on `problem` (options validated first). `what`
/// names the fit in errors. `known_sigma` (per group, unit): the noise of an earlier fit of the
/// same unit, taken as given: one robust solve (and the rejection's), no noise passes, ended at
/// `stage`'s tolerances; for a cross-validation fold started from the whole recording's
/// solution. Throws SolverError when a solve fails.
RobustFit fit_robustly(FitProblem& problem, const RobustFitOptions& options, const char* what,
                       const std::vector<double>* known_sigma = nullptr, SolveStage stage = SolveStage::Final);
/// The same for a calibration of `rec` (robust_fit_options).
inline RobustFit fit_robustly(FitProblem& problem, const Recording& rec, const MlOptions& options, const char* what,
                              const std::vector<double>* known_sigma = nullptr, SolveStage stage = SolveStage::Final) {
  return fit_robustly(problem, robust_fit_options(rec, options), what, known_sigma, stage);
}

/// Re-estimates the σ of every group whose σ was not given from the whitened residual norms
/// of a fit with `sigma`: σ_k² = SSR_k / (3 n_k) · n / (n − p) over the steps within
/// kOutlierSigma, n residuals and p free parameters in all.
void reestimate_sigmas(std::vector<double>& sigma, const RobustFitOptions& options, const StepNorms& norms,
                       std::size_t n_residuals, std::size_t n_parameters);

/// Throws SolverError ("the <what> failed: ...") when a solve failed.
void check_summary(const ceres::Solver::Summary& s, const char* what);

/// The loss of one residual block: Huber with threshold `huber_sigma` (none when 0), scaled by
/// kRejectedWeight when rejected; nullptr for plain least squares.
ceres::LossFunction* block_loss(double huber_sigma, bool rejected);
/// block_loss for the block of (step, triad) under `loss`.
ceres::LossFunction* block_loss(const LossSettings& loss, std::size_t step, std::size_t triad);

/// The blocks beyond kRejectSigma; empty when there are none.
Rejected gross_outliers(const StepNorms& norms);

/// Fills cal.step_fits and the outlier_step flags from the whitened residual norms, the
/// fitted angle of each step (deg, where the model has one) and the Huber threshold (σ units;
/// 0 = none).
void add_step_fits(Calibration& cal, const Recording& rec, const StepNorms& norms,
                   const std::vector<std::optional<double>>& angle_deg, double huber_sigma,
                   const Rejected& rejected = {});

/// Per triad Σ|r/σ|² over the steps whose norm is at most `exclude_sigma`, and their count.
std::vector<std::pair<double, int>> inlier_ssr(const StepNorms& norms, double exclude_sigma);

/// Copies each triad's 6 × 6 covariance of [misalignment, offset] and, where `scalar`, the σ of
/// its K from the covariance `cov` of the model's `columns`.
void assign_triad_covariances(Calibration& cal, const Eigen::MatrixXd& cov, const std::vector<Column>& columns,
                              bool scalar);

/// The triad's calibration from fitted values: angles wrapped into (−π, π].
TriadCalibration triad_result(const Triad& triad, const double* angles, const double* offset, const double* field_W,
                              double residual_rms, double noise_sigma);

/// Adds the not_converged flag when the last solve stopped before convergence.
void flag_convergence(Calibration& cal, const ceres::Solver::Summary& summary);

}  // namespace hddcal::detail
