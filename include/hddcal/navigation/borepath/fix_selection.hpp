// Which fixes a path is conditioned on: the one outlier policy of every conditioning on fixes
// (a coil's fixes of one bore, ranging fixes between two). The estimator that evaluates the
// fixes differs (path_fusion's smoother, intersect's joint solve); the rule does not:
//  1. Each fix against the surveys alone (its innovation against the surveys' own prediction
//     and σ): one beyond the threshold starts out, so that it cannot mask the good ones.
//  2. Among the fixes kept, the least probable by its leave-one-out test (against the surveys
//     and every other kept fix) is left out while it fails, one at a time.
//  3. A fix left out that the kept ones accept is taken back (the most probable first); a fix
//     taken back twice and left out again stays out.
// At the end every fix kept passes and every fix left out fails, so no fix is left out while a
// worse one is kept. The threshold is family-wise: the probability that any one of m good
// fixes is left out is `false_alarm` (Šidák: each fix's tail probability below
// 1 − (1 − false_alarm)^(1/m)), whatever their number. A loop that reaches its limit of changes
// is said in the Summary.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace hddcal {

/// A fix's verdict.
struct FixResult {
  bool used = true;
  /// z_f − E[z_f | every other fix used] (N, m) and its covariance: how far the fix lies from
  /// where the path and the other fixes put it.
  Eigen::Vector3d residual_N = Eigen::Vector3d::Zero();
  Eigen::Matrix3d residual_covariance_N = Eigen::Matrix3d::Zero();
  double normalised = 0.0;  ///< √(rᵀ C⁻¹ r): the Mahalanobis norm of the residual
  double chi2_probability = 1.0;  ///< its χ²(3) tail probability
};

/// The tail probability P(χ²(3) > x).
double chi2_3_tail(double x);

struct FixSelectionOptions {
  /// The family-wise false alarm: the probability that a good fix among all of them is left out.
  double false_alarm = 1e-3;
  /// Throws ArgumentError for a probability outside (0, 0.5).
  void validate() const;
};

/// What the selection did (in the style of Ceres' Solver::Summary).
struct FixSelectionSummary {
  std::size_t fixes = 0, used = 0;
  std::size_t left_out_by_pre_test = 0;  ///< beyond the threshold against the surveys alone
  std::size_t left_out_by_others = 0;    ///< left out by their leave-one-out test
  std::size_t taken_back = 0;            ///< left out, then accepted by the kept ones
  std::size_t passes = 0;                ///< evaluations of the fixes
  double per_fix_probability = 0.0;      ///< the Šidák threshold on each fix's χ²(3) tail
  bool stopped_at_limit = false;         ///< the loop reached its limit of changes (4m + 2)
  std::string brief() const;             ///< one line: "6 of 7 fixes used (1 left out by the others), 9 passes"
};

/// The per-fix tail probability of a family-wise `false_alarm` over `m` fixes (Šidák).
double per_fix_probability(double false_alarm, std::size_t m);

/// The fixes kept (per fix), by the rule above. `alone`: each fix's verdict against the surveys
/// alone; `evaluate(kept)`: every fix's verdict given the kept ones (a kept fix's leave-one-out,
/// a left-out one's against the kept), whose chi2_probability the rule compares. `summary`
/// receives what it did.
std::vector<bool> select_fixes(const std::vector<FixResult>& alone,
                               const std::function<std::vector<FixResult>(const std::vector<bool>&)>& evaluate,
                               const FixSelectionOptions& options, FixSelectionSummary& summary);

}  // namespace hddcal
