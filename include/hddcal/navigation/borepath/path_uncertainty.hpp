// The position uncertainty of a bore path from a survey tool's error model: every term's
// weighting function, the position derivatives of minimum curvature, and the propagation
// modes, per source and in total (the ISCWSA MWD method).
//
// Source: Williamson, SPE 67616 (2000), Appendix A: the error vectors e_k = (∂Δr_k/∂p_k +
// ∂Δr_{k+1}/∂p_k) σ_i ∂p_k/∂ε_i (eq. A-4..A-6, with the balanced-tangential derivatives of
// minimum curvature), e*_K = ∂Δr_K/∂p_K σ_i ∂p_K/∂ε_i at the station of interest, and their
// sums: random Σ e_k e_kᵀ + e*e*ᵀ, systematic (Σ e_k + e*)(Σ e_k + e*)ᵀ (eq. A-28). Checked
// against the ISCWSA example workbooks (tests/data/iscwsa/, tests/navigation/borepath/test_path_uncertainty.cpp).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "hddcal/core/error_model.hpp"

namespace hddcal {

/// How the first course (tie-on → first station) takes the first station's angular errors.
enum class FirstCourse {
  /// As any course: half from the first station (the tie-on is error-free). ISCWSA Rev4.
  HalfWeight,
  /// The tie-on's direction is the first station's: its inclination and azimuth errors act
  /// over the whole first course. ISCWSA Rev5 (its workbook's diagnostic data).
  WholeCourse,
};

struct PathUncertaintyOptions {
  FirstCourse first_course = FirstCourse::WholeCourse;
  /// The tortuosity of the course-length terms (XCL, SPE 187249), rad/m: 1°/100 ft.
  double tortuosity_rad_per_m = 0.000572615;
  /// Keep every source's covariance per station (terms × stations × 72 B); false keeps only
  /// the total (PathUncertainty::source_covariance left empty).
  bool per_source = true;
  /// The first station's position in the site's frame: north, east, true vertical depth (m).
  /// Every position and TVD is this plus the minimum-curvature offset from the first station.
  Eigen::Vector3d origin_N = Eigen::Vector3d::Zero();
  /// Throws ArgumentError for a tortuosity outside 0…1 rad/m or an origin not finite.
  void validate() const;
};

/// The options a model implies: its header's tortuosity; WholeCourse for revision 5 and
/// later, HalfWeight for earlier; without a revision, WholeCourse when the model has
/// course-length terms (a Rev5-generation table), else HalfWeight.
PathUncertaintyOptions options_for(const ErrorModel& model);

struct PathUncertainty {
  std::vector<Eigen::Vector3d> position_N;  ///< north, east, down (m): origin_N + minimum curvature
  std::vector<double> tvd_m;                ///< true vertical depth: position_N's down (m)
  std::vector<std::string> sources;         ///< the terms' codes, in the model's order
  /// source_covariance[i][k]: the covariance of station k's position from term i (N, m²).
  std::vector<std::vector<Eigen::Matrix3d>> source_covariance;
  std::vector<Eigen::Matrix3d> covariance_N;  ///< the sum over the terms (m²)
};

/// The positions of `stations` and their covariances under `model` at the site `reference`.
///
/// Per term: the weighting functions evaluated at every station (Inc, AzT, AzM = AzT −
/// declination, Dip, BField, Gfield, MD, TVD); near vertical (inclination below the
/// reference's limit) the singularity formulas as a position error per metre of course,
/// for terms that have them. Terms whose formulas read the previous station (IncPrev, AzPrev,
/// MDPrev), or whose weighting function is XCL, are course-length terms (SPE 187249):
/// magnitude × course length × max(direction change over the course, tortuosity × course),
/// along the high side (a code ending in H: the inclination change) or to the right (ending
/// in L or A: sin I × the azimuth change, none after a vertical station), both otherwise.
/// They follow the paper, not their formula cells: the workbooks' cells (a constant 0.02165,
/// the same two formulas on both rows) disagree with the workbooks' own diagnostic data,
/// which the paper's form with the header's tortuosity (1°/100 ft) reproduces. Throws InputError (the model's file and
/// the term's line) for a non-finite error: a formula singular where the term has no
/// singularity formulas.
PathUncertainty path_uncertainty(const std::vector<BoreStation>& stations, const ErrorModel& model,
                                 const SiteReference& reference, const PathUncertaintyOptions& options);

/// One error term as a linear model of the path's error (the same e_k path_uncertainty sums):
/// its amplitude ε (unit normal; one per station for a random term, one shared by every
/// station for a systematic one) moves station k by
///   systematic: Δr_k = ε (e_star_k + Σ_{j<k} e_j),   random: Δr_k = ε_k e_star_k + Σ_{j<k} ε_j e_j
/// (m, N). e_0 = 0: the tie-on carries no error of the survey.
struct PathTermErrors {
  std::string code;
  Propagation propagation = Propagation::Systematic;
  std::vector<Eigen::Vector3d> e, e_star;  ///< per station (m per unit amplitude)
  /// Per station the rotation of the unit's orientation there (N frame, rad per unit
  /// amplitude): an inclination error δI about the bore's right, an azimuth error δA about
  /// the vertical, ω = δI right + δA down. A vector turned to north with that orientation
  /// moves by ω × v. Zero for the course-length terms and near vertical (errors of the course,
  /// not of the station's orientation), and for a term that does not turn the measured
  /// attitude (turns_measured_attitude).
  std::vector<Eigen::Vector3d> omega;
};

/// Whether a term's error turns the unit's measured attitude (and so a vector the unit measured
/// and turned to north with it, a coil's relative position): the sensor, reference
/// (declination), magnetic and interference terms. Not the tool-in-hole terms (Type `Align`:
/// SAG, SAGE, XYM1–4: the housing lies askew in the hole, but its sensors measure the housing's
/// own attitude, and the coil in the housing's frame, correctly) nor the depth terms (Type
/// `Depth`). Without a Type, by the ISCWSA codes (SAG…, XYM…, XCL…, DRF…, DSF…, DST…).
bool turns_measured_attitude(const ErrorTerm& term);
/// Every term's errors along `stations` (path_uncertainty's linearisation); same throws.
std::vector<PathTermErrors> path_term_errors(const std::vector<BoreStation>& stations, const ErrorModel& model,
                                             const SiteReference& reference, const PathUncertaintyOptions& options);

}  // namespace hddcal
