// The drill string's magnetic interference of a run, estimated from all its survey stations at
// once (docs/model.md, "The drill string's interference"): maximum likelihood with the covariance, each station's
// orientation its own parameter block, the run's interference and the local field global.
//
// The model of a station i (housing frame H, readings corrected with the calibration):
//
//   g_i   = C_H_N(A_i, P_i, R_i) [0, 0, G]                                   (mg)
//   b_k,i = C_H_N(A_i, P_i, R_i) [F cos I, 0, F sin I] + ΔB_k                 (nT)
//   ΔB_k  = [a_kᵀ p, c_k,y, c_k,z]
//
// with A, P, R the station's magnetic azimuth, pitch and roll, G the gravity, F and I the local
// total field and dip, p the axial terms (the BHA's pole strengths, nT·m², a_k their field per
// unit strength at magnetometer k, core/bha.hpp; without a BHA one axial field per
// magnetometer, nT) and c_k the constant cross-axial field of magnetometer k (nT). What tells:
//
//   - the magnetometers' difference b_1 − b_2 = ΔB_1 − ΔB_2 at every station, whatever the
//     orientation (mode Dual);
//   - multi-station analysis: the reference's F and I as priors with the model's σ, so that
//     |b| and the dip against them show an axial error wherever the axis is not perpendicular
//     to the field (mode Msa: the magnetometers' mean, their difference unused).
//
// Every interference term has a weak Gaussian prior (InterferenceOptions): a combination the
// run cannot determine then keeps the prior's σ instead of a confident wrong value, and the
// estimate says which terms are determined and why the others are not.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "hddcal/core/bha.hpp"
#include "hddcal/core/recording.hpp"

namespace hddcal {

/// Which information the estimate uses.
enum class InterferenceMode {
  Auto,  ///< everything there is: the difference (≥ 2 magnetometers) and the reference (if given)
  Dual,  ///< the magnetometers' difference alone; the local field a free parameter
  Msa,   ///< multi-station analysis of the magnetometers' mean against the reference
  Off,   ///< no estimate
};
const char* to_string(InterferenceMode m);
/// The mode named "auto", "dual", "msa" or "off"; unset for any other text.
std::optional<InterferenceMode> interference_mode_from_string(const std::string& text);

/// The reference field at the site with its 1σ (a model's error model or a local survey).
struct ReferencePrior {
  double field_nT = 0.0;        ///< total field F (nT)
  double dip_rad = 0.0;         ///< dip I (rad, positive down)
  double field_sigma_nT = 0.0;  ///< 1σ of F (nT), > 0
  double dip_sigma_rad = 0.0;   ///< 1σ of I (rad), > 0
  /// Throws ArgumentError for a field outside 10 000…100 000 nT, a dip outside ±90° or a σ not > 0.
  void validate() const;
};

struct InterferenceOptions {
  InterferenceMode mode = InterferenceMode::Auto;
  /// The BHA's geometry: its poles are the axial terms. Without it each magnetometer has an
  /// axial field of its own.
  std::optional<BhaGeometry> bha;
  /// 1σ of the axial terms' prior, as the field a term gives at the nearest magnetometer (nT):
  /// twice the largest typical axial interference (100–500 nT, interference.md), weak
  /// against what a run determines (a few nT).
  double axial_prior_nT = 1000.0;
  /// 1σ of the cross-axial fields' prior (nT): typical ones are tens of nT.
  double cross_prior_nT = 300.0;
  /// Noise σ per component of a station's reading: accelerometer (mg), magnetometers (nT);
  /// 0 = estimated from the run's residuals.
  double acc_sigma_mg = 0.0, mag_sigma_nT = 0.0;
  /// Huber threshold on a station's whitened residual norm (σ units); beyond 10σ a station is
  /// rejected (as the calibration's robust fit does).
  double huber_sigma = 3.0;
  /// A term is determined when the run leaves it at most this fraction of its prior's σ.
  double determined_ratio = 0.5;
  int max_iterations = 100;
  /// Per triad (the readings' order; empty: none) the covariance of a field constant over the
  /// run that its readings carry besides the interference (nT², H): the calibration's offset
  /// errors, C Σ_o Cᵀ. The run cannot tell such a field from the interference, so the terms
  /// absorb it: their σ include it (InterferenceTerm::sigma_calibration), while the correction
  /// of each magnetometer, which removes both, does not depend on it.
  std::vector<Eigen::Matrix3d> constant_field_covariance_H;
  /// Polled by every solve (not owned; nullptr: none): Interrupted when it turns true.
  const std::atomic<bool>* stop = nullptr;
  /// Throws ArgumentError naming the first option out of range (priors > 0, σ ≥ 0, ratio in
  /// (0, 1), iterations ≥ 1) or a BHA its own validate() refuses.
  void validate() const;
};

/// What an estimated term is.
enum class InterferenceTermKind {
  Pole,               ///< a pole of the BHA's steel ("pole behind", "pole ahead"; nT·m²)
  MagnetometerAxial,  ///< a magnetometer's own axial field, without a BHA ("mag1 axial"; nT)
  CrossAxial,         ///< a magnetometer's cross-axial field along y or z ("mag1 cross (y)"; nT)
  AxialField,         ///< the axial field at a magnetometer, the poles' sum there ("mag1 axial field"; nT)
  FieldTotal,         ///< the local field's magnitude ("Btotal"; nT)
  Dip,                ///< the local field's dip ("dip"; deg)
  Gravity,            ///< the local gravity ("gravity"; mg)
};
/// "pole", "axial", "cross_axial", "axial_field", "btotal", "dip", "gravity".
const char* to_string(InterferenceTermKind k);

/// Why a run cannot determine a term (its σ stays near its prior's).
enum class UndeterminedReason {
  DifferenceOnly,       ///< mode dual: the magnetometers' difference fixes only the difference of their axial fields
  NeedsReference,       ///< the common axial part needs the reference field (mode auto or msa with a reference)
  AxisAcrossTheField,   ///< the axis stays near perpendicular to the field (a level bore heading magnetic E or W)
  RollTooUniform,       ///< the roll varies too little to tell a cross-axial field from the Earth's
};
/// "difference_only", "needs_reference", "axis_across_the_field", "roll_too_uniform".
const char* to_string(UndeterminedReason r);

/// One estimated term, for people and files.
struct InterferenceTerm {
  InterferenceTermKind kind = InterferenceTermKind::Pole;
  std::string triad;         ///< the magnetometer of a per-magnetometer term (empty otherwise)
  std::string name;          ///< "pole behind", "mag1 axial", "mag2 cross (y)", "mag1 axial field", "Btotal", ...
  std::string unit;          ///< "nT·m²", "nT", "deg", "mg"
  double value = 0.0;        ///< in `unit`
  double sigma = 0.0;        ///< 1σ, in `unit`: the run's noise and the calibration's share
  double sigma_calibration = 0.0;  ///< the calibration's offsets' share of sigma (in quadrature)
  double prior_sigma = 0.0;  ///< the prior's 1σ; 0 = no prior
  bool determined = true;    ///< σ ≤ determined_ratio × prior σ (always, without a prior)
  std::vector<UndeterminedReason> reasons;  ///< for a term not determined: why, as codes
  std::string why;           ///< the same for people, with the run's values (the angle, the roll's spread)
};

/// How one station fitted.
struct InterferenceStationFit {
  std::string label;             ///< the station's name (or its index)
  double residual_sigma = 0.0;   ///< worst whitened residual norm of its readings (σ units)
  double weight = 1.0;           ///< Huber weight (× 10⁻⁴ when rejected)
  bool outlier = false;          ///< beyond kOutlierSigma
  bool rejected = false;         ///< beyond 10σ: rejected
};

struct InterferenceEstimate {
  InterferenceMode mode = InterferenceMode::Off;  ///< the mode used (Auto resolved)
  std::vector<std::string> triads;                ///< the run's triads, in the readings' order
  /// The interference terms' values θ (axial terms, then cross-axial y, z per magnetometer; the
  /// units of `terms`) and their covariance, the stations' orientations and the local field
  /// marginalised.
  Eigen::VectorXd theta;
  Eigen::MatrixXd covariance;
  /// Per triad (the readings' order) the 3 × θ map of ΔB_H = map θ (nT); zero for the
  /// accelerometer.
  std::vector<Eigen::MatrixXd> field_map;
  /// θ's terms in order; then per magnetometer its axial field ("mag1 axial field", nT), the
  /// combination a correction uses; then Btotal, dip and gravity.
  std::vector<InterferenceTerm> terms;
  double field_nT = 0.0, dip_rad = 0.0, gravity_mg = 0.0;  ///< the local field estimated
  double acc_sigma_mg = 0.0, mag_sigma_nT = 0.0;           ///< the noise used (given or estimated)
  /// Per triad (the readings' order) the RMS per component of its fit's whitened residuals
  /// over the stations kept: 1 where the noise used explains them; beyond, a misfit the noise
  /// does not (a calibration a little off), by which a station's noise σ is to be grown.
  std::vector<double> noise_scale;
  std::vector<InterferenceStationFit> stations;
  int iterations = 0;              ///< Levenberg–Marquardt iterations over all solves
  std::vector<std::string> notes;  ///< what is not determined and why; stations rejected

  bool empty() const { return theta.size() == 0; }
  /// ΔB_H (nT) at triad `k` (the readings' order) by the estimate; zero when empty.
  Eigen::Vector3d field_at(std::size_t k) const;
  /// field_at for every triad: the correction SurveyOptions::interference_H takes.
  std::vector<Eigen::Vector3d> correction() const;
  /// 1σ of the magnetometers' mean axial field that the estimate leaves (nT): √(r Σ_θ rᵀ), r the
  /// mean of the magnetometers' field maps' axial rows (what a tool model's AMIL takes; the
  /// estimate file's reader computes the same from its field_map and covariance). 0 when empty.
  double mean_axial_sigma_nT() const;
};

/// Estimates the interference of a run. `readings_H[i][k]`: station i's reading of triad k in
/// the housing frame (calibrated), the accelerometer first as in `triads`; `labels` names the
/// stations in messages (empty: their index). `reference` is needed by Msa (and used by Auto
/// where given). Throws ArgumentError for a mode the unit or the reference cannot serve (Dual
/// with one magnetometer, Msa without a reference), fewer than 3 stations or a BHA that does
/// not place every magnetometer; SolverError when the fit fails. Mode Off returns an empty
/// estimate.
InterferenceEstimate estimate_interference(const std::vector<Triad>& triads,
                                           const std::vector<std::vector<Eigen::Vector3d>>& readings_H,
                                           const std::optional<ReferencePrior>& reference,
                                           const InterferenceOptions& options,
                                           const std::vector<std::string>& labels = {});

}  // namespace hddcal
