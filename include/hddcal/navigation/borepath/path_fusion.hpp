// One trajectory from surveys and coil fixes (docs/model.md, "One trajectory from surveys and coil fixes"): every station's
// position conditioned on every located coil, before and after it (a smoother).
//
// The survey path's error is linear in the error model's amplitudes (path_term_errors): a
// systematic term is one unit-normal amplitude shared by every station it reaches, a random term
// one per station. A coil fix at measured depth md measures
//   z = p_survey(md) + rel − c = δr(md) + ω(md) × rel + n_rel − n_coil        (N frame, m)
// where p_survey is the surveyed position of the unit, rel the tracker's coil position relative
// to it (turned to north with the unit's own orientation, hence ω × rel, the orientation's error
// at that depth), c the coil's surveyed position, δr the survey's position error. Every δr and
// z are jointly Gaussian under the model's prior, so the smoothed error of station k is
//   δr̂_k = Σ_kz S⁻¹ z,   P_k|z = P_k − Σ_kz S⁻¹ Σ_zk,   S = Σ_zz + R
// and the fused position p_k − δr̂_k, evaluated by the one conditioning engine
// (path_conditioning.hpp: a Kalman filter forward and the modified Bryson–Frazier smoother back
// over the stations, linear in the stations and the fixes).
//
// Between stations the error is interpolated linearly in md (the survey's position at md on its
// minimum-curvature arc). A fix is tested first against the survey alone (z_f against its prior
// covariance S_ff), then against the path and all the other fixes kept by its leave-one-out
// residual z_f − E[z_f | z_others] (its Mahalanobis norm, χ² with 3 degrees of freedom): the
// worst beyond the threshold is left out and the test repeated, and a fix left out that the
// fixes kept accept is taken back, so that at the end every fix kept passes and every fix left
// out fails (fix_selection.hpp: one rule for every conditioning on fixes, its threshold
// family-wise over the fixes). When fewer than half the fixes remain, the fixes and the survey contradict each
// other (another frame, no tie-on, other units, an error model far too narrow): no path.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "hddcal/core/path_fix.hpp"
#include "hddcal/core/error_model.hpp"
#include "hddcal/navigation/borepath/fix_selection.hpp"
#include "hddcal/navigation/borepath/path_conditioning.hpp"
#include "hddcal/navigation/borepath/path_uncertainty.hpp"

namespace hddcal {

struct FusionOptions {
  /// The family-wise false alarm of the fixes' tests (fix_selection.hpp): a good fix among all
  /// m of them is left out with this probability (each fix's χ²(3) tail below
  /// 1 − (1 − p)^(1/m): 1e-3 over 7 fixes a Mahalanobis norm beyond 4.5).
  double outlier_probability = 1e-3;
  /// Polled between the tests and along the stations (not owned; nullptr: none): when it turns
  /// true fuse_fixes throws Interrupted.
  const std::atomic<bool>* stop = nullptr;
  /// Throws ArgumentError for a probability outside (0, 0.5).
  void validate() const;
};

struct FusedPath {
  std::vector<Eigen::Vector3d> position_N;    ///< per station: the fused position (N, E, TVD; m)
  std::vector<Eigen::Matrix3d> covariance_N;  ///< and its posterior covariance (m²)
  std::vector<FixResult> fixes;               ///< per fix, in the input's order
  int used = 0;                               ///< the fixes the path is conditioned on
  FixSelectionSummary summary;                ///< what the selection of the fixes did
  /// The conditioning's state at the last station fused (path_conditioning.hpp), for stations
  /// appended beyond it without new fixes (extend_bore_path).
  std::optional<ConditionedTail> tail;
};

/// `survey` (path_uncertainty of `stations`) conditioned on `fixes`, with `terms` the same
/// path's term errors (path_term_errors). Throws ArgumentError for a fix outside the stations'
/// md range (InputError at its md's cell for a fix read from a file), with a covariance not
/// positive definite or a relative position beyond kMaxTrackingRangeM; InconsistentError when
/// fewer than half the fixes pass (the message names the likely cause); Interrupted on stop.
/// Cost: one pass of condition_on_fixes, O((n + m) d²) for a state of d = S + 3 + 2R (S
/// systematic, R random terms), per verdict: linear in the stations and in the fixes.
FusedPath fuse_fixes(const std::vector<BoreStation>& stations, const PathUncertainty& survey,
                     const std::vector<PathTermErrors>& terms, const std::vector<PathFix>& fixes,
                     const FusionOptions& options = {});

/// `fused` (fuse_fixes's of the first stations of `stations`, with the first fixes of `fixes`)
/// taken on to `stations` (`survey` and `terms` of all of them) and to the fixes after its own,
/// none before its last station, from its tail (extend_conditioning): the new stations
/// conditioned on every fix; each new fix tested against the state where it lies (its leave-one-
/// out test, no fix lying after it) at the family-wise threshold over all the fixes, and kept
/// or left out; the stations before a new fix keep what they had (the pass back over the bore is
/// a fusion of the whole). `fused.used` counts the new fixes kept. False, `fused` unchanged,
/// where it cannot be taken on so (no tail, fewer stations or fixes, a new fix before its last
/// station); throws ArgumentError for a new fix as fuse_fixes.
bool extend_fused_path(FusedPath& fused, const std::vector<BoreStation>& stations, const PathUncertainty& survey,
                       const std::vector<PathTermErrors>& terms, const std::vector<PathFix>& fixes,
                       const FusionOptions& options = {});

}  // namespace hddcal
