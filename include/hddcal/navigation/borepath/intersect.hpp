// Two drill heads meeting (docs/intersect.md): bore A carries the sensor unit, bore B the coil
// in its BHA; A's unit locates B's coil (ranging fixes) while both advance. Both bores' paths
// are conditioned on every ranging fix at once, over both bores' error terms.
//
// The linear model. Each bore's position error at station k is Δ_k = Σ_t ε_t J_t,k (ISCWSA's
// propagation, path_term_errors): a systematic term one amplitude per bore, a random term one
// per station. Between the bores a global (G) term is one amplitude for both (the site's
// reference: the declination's error is the same), a systematic (S) or well-by-well (W) term
// independent. A ranging fix f, the coil at B's md b_f relative to A's unit at a_f turned to
// north with A's orientation there, measures
//
//   z_f = p_B(b_f) − p_A(a_f) + ω_A(a_f) × z_f + n_f,        n_f ~ N(0, R_f)
//
// (ω_A: A's orientation error at a_f, shared with A's station). With p̂ the surveyed paths
// (p̂ = p + Δ) the innovation y_f = z_f − (p̂_B(b_f) − p̂_A(a_f)) = Δ_A(a_f) − Δ_B(b_f) +
// ω_A(a_f) × z_f + n_f is linear in the amplitudes; every station of both bores is conditioned
// on y by the Gaussian rule (E[Δ | y] = C_Δy S⁻¹ y, Cov = C_ΔΔ − C_Δy S⁻¹ C_yΔ), evaluated by
// the one conditioning engine (path_conditioning.hpp: each ranging fix a factor with a leg on
// each bore, linear in the stations and in the fixes), whose one outlier policy it shares with
// the path fusion.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "hddcal/core/error_model.hpp"
#include "hddcal/core/path_fix.hpp"
#include "hddcal/navigation/borepath/path_fusion.hpp"
#include "hddcal/navigation/borepath/path_pipeline.hpp"
#include "hddcal/navigation/borepath/path_uncertainty.hpp"

namespace hddcal {

struct IntersectOptions {
  PathUncertaintyOptions uncertainty_a, uncertainty_b;  ///< each bore's propagation (origin from its tie-on)
  TieOn tie_on_a, tie_on_b;  ///< each bore's entry, in one frame (true N, E, TVD; m)
  /// The family-wise false alarm of the fixes' tests (fix_selection.hpp, as the path fusion's).
  double outlier_probability = 1e-3;
  /// A floor on every fix's σ, isotropic (m): what a fix's own covariance, from the coil field's
  /// noise alone, leaves out (the coil's moment, the magnetometers' places, the housing's steel)
  /// and at a few metres is larger than it: the tracker's σ there is tenths of a millimetre.
  double fix_floor_m = 0.005;
  /// Throws ArgumentError for a tie-on not finite or a probability outside (0, 0.5).
  void validate() const;
};

/// What the driller needs at the meeting.
struct Meeting {
  Eigen::Vector3d a_end_N = Eigen::Vector3d::Zero(), b_end_N = Eigen::Vector3d::Zero();  ///< the last stations, fused
  double a_md_m = 0.0, b_md_m = 0.0;
  std::string a_md_text, b_md_text;
  /// B's last station − A's, fused and by the surveys alone, with their covariances (m, m²).
  Eigen::Vector3d b_minus_a = Eigen::Vector3d::Zero(), b_minus_a_survey = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero(), covariance_survey = Eigen::Matrix3d::Zero();
  /// The fused vector along A's last direction, to its right, up (m).
  double ahead_m = 0.0, right_m = 0.0, up_m = 0.0;
  /// The vector's drilling inclination and true azimuth (deg), and the constant-curvature turn
  /// from A's last station and direction onto B's last station (deg per 30 m).
  double steer_inclination_deg = 0.0, steer_azimuth_deg = 0.0, dogleg_deg_per_30m = 0.0;
  /// That turn's toolface: the direction of the turn across A's hole, from A's high side
  /// clockwise looking down the hole (0 build, 90 right, 180 drop, 270 left; deg), and in words
  /// ("build and turn right").
  double toolface_deg = 0.0;
  std::string turn;
  /// B's hole at its last station (drilling inclination, true azimuth; deg), and the angle
  /// between A's direction arriving there on the turn and B's hole back from its bit (the
  /// stab-in angle: 0 enters B's hole straight; deg).
  double b_inclination_deg = 0.0, b_azimuth_deg = 0.0, stab_in_deg = 0.0;
  /// The meeting in the driller's words, one line.
  std::string words;
};

struct Intersection {
  BorePath a, b;                  ///< each bore: survey alone and fused (fused->fixes empty)
  std::vector<FixResult> fixes;   ///< per ranging fix, in the input's order
  int used = 0;
  FixSelectionSummary summary;    ///< what the selection of the fixes did (fix_selection.hpp)
  Meeting meeting;
};

/// Both bores conditioned on the ranging fixes. Stations as compute_bore_path takes them, each
/// from its tie-on; `model_b` may be `model_a`. Throws ArgumentError for a fix outside either
/// bore's md, a covariance not positive definite or a vector beyond kMaxTrackingRangeM;
/// InconsistentError when fewer than half the fixes pass (the message gives their median offset).
Intersection intersect_bores(const std::vector<BoreStation>& stations_a, const ErrorModel& model_a,
                             const std::vector<BoreStation>& stations_b, const ErrorModel& model_b,
                             const SiteReference& reference, const IntersectOptions& options,
                             const std::vector<RangingFix>& fixes);

}  // namespace hddcal
