// The one engine that conditions bores on fixes (docs/model.md, "One conditioning engine"): one
// bore or several, a coil's fixes of one bore (path_fusion), ranging fixes between two
// (intersect), as one linear-Gaussian problem over the error model's amplitudes.
//
// The factor graph. Each bore's position error at station k is, in unit-normal amplitudes,
//   δr_k = G_k α + W_k + E*_k ε_k,        W_k = Σ_{j<k} E_j ε_j
// with α the systematic amplitudes (a Global term is one amplitude for every bore, the site's
// reference; a Systematic or Well-by-well term one per bore), ε_k station k's random amplitudes
// and W_k their walk. Its orientation error there is ω_k = Gω_k α + Eω_k ε_k. A fix is a sum of
// legs, each a point of one bore at an md (linear between its stations, as the minimum-
// curvature position is to first order), measuring
//   y = Σ_legs [ s δr(md) + ω(md) × v ] + n,        n ~ N(0, R)
// (s = ±1: a coil fix y = p_survey + rel − c is +δr + ω × rel; a ranging fix's y = rel − (p̂_B −
// p̂_A) is +δr_A + ω_A × rel − δr_B). A leg whose vector was turned with the unit's attitude at
// its own epoch (random_attitude false) shares the station's systematic orientation errors but
// not its random ones.
//
// It is solved as a smoother along one chain: the state holds α and per bore (W, ε_k, ε_{k−1});
// each bore's stations are taken in turn as the fixes need them (both bores of a ranging fix at
// its two points together), a Kalman filter forward and the modified Bryson–Frazier smoother
// back (no inverse of a state covariance: α's unused amplitudes have zero variance). A fix whose
// point on a bore the chain has already passed (the fixes do not advance along both bores
// together) is taken from a copy of that bore's state kept from where the chain passed it.
// Cost per pass: O((n + m) d²) for n stations of all bores, m fixes and a state of
// d = S + Σ_bores (3 + 2 R_b) (+ 3 + 2 R per copy): linear in the stations and the fixes.
//
// Which fixes are kept is fix_selection's one rule (a pre-test against the surveys alone, the
// worst left out while it fails, a fix the kept ones accept taken back), each of its
// evaluations one pass.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <cstddef>
#include <string>
#include <vector>

#include "hddcal/core/error_model.hpp"
#include "hddcal/navigation/borepath/fix_selection.hpp"
#include "hddcal/navigation/borepath/path_uncertainty.hpp"

namespace hddcal {

/// One bore's survey: its stations (md ascending, m) and each error term's errors along them
/// (path_term_errors of the same stations).
struct ConditionedBore {
  const std::vector<BoreStation>* stations = nullptr;
  const std::vector<PathTermErrors>* terms = nullptr;
};

/// One point of a fix: a bore at an md.
struct FixLeg {
  std::size_t bore = 0;   ///< index into the bores
  double md_m = 0.0;      ///< within the bore's stations (m)
  double sign = 1.0;      ///< +1 or −1: how the bore's position error enters the fix
  /// The vector the bore's attitude there turned to north (N frame, m; zero: none); it moves
  /// by ω × v.
  Eigen::Vector3d turned_N = Eigen::Vector3d::Zero();
  /// Whether the station's random attitude errors turned it (false: the unit's attitude at its
  /// own epoch, whose noise the fix's covariance holds).
  bool random_attitude = true;
};

/// One fix: its legs, its innovation (the measurement less the surveys' prediction) and noise.
struct ConditioningFix {
  std::vector<FixLeg> legs;
  Eigen::Vector3d innovation_N = Eigen::Vector3d::Zero();  ///< y (m)
  Eigen::Matrix3d noise_N = Eigen::Matrix3d::Identity();   ///< R (m²), positive definite
};

struct ConditioningOptions {
  /// fix_selection's family-wise false alarm over the fixes.
  double false_alarm = 1e-3;
  /// Polled along the stations (not owned; nullptr: none): when it turns true, Interrupted.
  const std::atomic<bool>* stop = nullptr;
  /// Throws ArgumentError for a probability outside (0, 0.5).
  void validate() const;
};

/// One bore conditioned: per station E[δr_k | fixes kept] and Cov(δr_k) − Cov(δr_k | fixes kept).
struct ConditionedShift {
  std::vector<Eigen::Vector3d> shift_N;    ///< m
  std::vector<Eigen::Matrix3d> reduction_N;  ///< m²
};

/// A bore's state at its last station given the fixes kept: the filter's there, which no fix
/// lies beyond, so the smoothed one. Stations appended to the bore without new fixes follow from
/// it by the model alone (extend_conditioning): the fixes say nothing more of the stations it
/// had, and of each new one what its state carried on from here says.
struct ConditionedTail {
  std::size_t station = 0;          ///< the bore's last station (its index)
  std::vector<std::string> terms;   ///< the bore's terms' codes, in order: the model it extends with
  std::vector<Eigen::Index> columns;  ///< per systematic term its column of α
  Eigen::Index R = 0;               ///< the random terms
  /// E[·| fixes] and covariance of [α (S), W_k (3), ε_k (R), ε_{k−1} (R)] (unit amplitudes, m).
  Eigen::VectorXd mean;
  Eigen::MatrixXd covariance;
  Eigen::MatrixXd sum_N;            ///< 3 × S: Σ_{j<k} e_j of each systematic term's column (m)
  Eigen::Matrix3d walk_prior_N = Eigen::Matrix3d::Zero();  ///< Cov(W_k) (m²)
};

struct Conditioning {
  std::vector<ConditionedShift> bores;  ///< per bore, in the input's order
  std::vector<ConditionedTail> tails;   ///< per bore, at its last station
  std::vector<FixResult> fixes;         ///< per fix: kept, its leave-one-out verdict; left out, against the kept
  std::vector<FixResult> alone;         ///< per fix: against the surveys alone (the pre-test)
  FixSelectionSummary summary;
  /// The bores' last stations stacked (3 per bore): E[δr | fixes], their joint prior covariance
  /// and its reduction by the fixes (m, m²), for what is said of them together (B − A at a
  /// meeting; a Global term correlates the bores).
  Eigen::VectorXd end_shift_N;
  Eigen::MatrixXd end_prior_N, end_reduction_N;
};

/// Every bore conditioned on the fixes kept by fix_selection's rule. Throws ArgumentError for a
/// leg's md outside its bore or a bore not of its terms; Interrupted on stop. The caller says what
/// too few fixes kept means.
Conditioning condition_on_fixes(const std::vector<ConditionedBore>& bores, const std::vector<ConditioningFix>& fixes,
                                const ConditioningOptions& options = {});

/// What a tail taken on gives.
struct TailExtension {
  /// Per station from the tail's (again: a fix there moves it) to the grown bore's last:
  /// E[δr_k | fixes] and the reduction of Cov(δr_k).
  ConditionedShift stations;
  /// Per new fix (in the input's order): its test against the state where it lies, given the
  /// stations and every fix before it along the bore (no fix lies after it: its leave-one-out
  /// test), kept where its χ²(3) probability is at least the one asked.
  std::vector<FixResult> fixes;
};

/// The stations of `grown` from `tail`'s on (the bore it was made of with stations appended; its
/// term errors path_term_errors of all of them, the same model), conditioned on the tail's fixes
/// and on `fixes` (coil fixes of this one bore, none before the tail's station), each new fix
/// tested where the chain reaches it and kept where its χ²(3) probability ≥
/// `per_fix_probability`; `tail` moved on to grown's last station. Without new fixes exact: what
/// condition_on_fixes gives on the grown bore. With them, a Kalman filter's step: each station
/// from where a fix lies on, and the state at the end, are conditioned on every fix (at the end
/// exactly the smoother's); the stations before a new fix are not (the smoother's pass back over
/// the bore, which a refit of the whole makes). Cost O((n + m) d²) for n new stations and m new
/// fixes. Throws ArgumentError for a bore of fewer stations or of other terms, a fix before the
/// tail's station or not of one leg on this bore.
TailExtension extend_conditioning(ConditionedTail& tail, const ConditionedBore& grown,
                                  const std::vector<ConditioningFix>& fixes = {}, double per_fix_probability = 0.0);

}  // namespace hddcal
