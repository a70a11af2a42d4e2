#include "hddcal/navigation/borepath/intersect.hpp"
#include "hddcal/navigation/borepath/fix_selection.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/navigation/borepath/bore_path.hpp"
#include "hddcal/navigation/borepath/path_conditioning.hpp"

namespace hddcal {
namespace {

using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;

/// One bore: its stations from the tie-on, the survey and its term errors.
struct BoreModel {
  std::vector<BoreStation> st;  ///< from the tie-on (its station first where prepended)
  bool prepended = false;
  PathUncertainty survey;
  std::vector<PathTermErrors> terms;
  /// Σ over the terms of |ω_k|²: the prior variance of the orientation's error at each station (rad²).
  std::vector<double> omega_variance;
};

BoreModel bore_model(const std::vector<BoreStation>& stations, const ErrorModel& model, const SiteReference& ref,
                     PathUncertaintyOptions uo, const TieOn& tie_on, const char* what) {
  BoreModel b;
  b.st = stations_from_tie_on(stations, tie_on, what, b.prepended, ref.declination_rad);
  uo.origin_N = tie_on.position_N;
  uo.per_source = false;
  b.survey = path_uncertainty(b.st, model, ref, uo);
  b.terms = path_term_errors(b.st, model, ref, uo);
  b.omega_variance.assign(b.st.size(), 0.0);
  for (const PathTermErrors& t : b.terms)
    for (std::size_t k = 0; k < b.st.size(); ++k) b.omega_variance[k] += t.omega[k].squaredNorm();
  return b;
}

/// A fix's md on a bore, within the bore (an md within kMdRoundingM of an end is that end).
double md_on(const BoreModel& b, double md, const char* what, const RangingFix& f) {
  const std::vector<BoreStation>& st = b.st;
  if (md < st.front().md_m - kMdRoundingM || md > st.back().md_m + kMdRoundingM)
    throw ArgumentError(fmt::format("{} line {}: {} {:g} m lies outside the bore ({:g}–{:g} m)", f.source, f.line, what,
                                    md, st.front().md_m, st.back().md_m));
  return std::clamp(md, st.front().md_m, st.back().md_m);
}

/// A ranging fix as the conditioning's factor (path_conditioning.hpp): its innovation
///   y = z − (p̂_B(b) − p̂_A(a)) = δr_A(a) + ω_A(a) × z − δr_B(b) + n
/// and its noise: the tracker's covariance, a floor, and the turn's second-order term the linear
/// model leaves out. A's orientation error ω turns z by ω × z + ½ ω × (ω × z): the second part
/// shortens z by |z| |ω⊥|²/2, whose mean and spread (|z| σ², √2 |z| σ² for ω⊥ normal with σ² per
/// axis: the prior's, half the trace of Cov(ω)) enter along z as noise.
ConditioningFix factor_of(const BoreModel& A, const BoreModel& B, const RangingFix& x, double floor_m) {
  if (!x.rel_N.allFinite() || Eigen::LLT<Mat3>(x.rel_covariance_N).info() != Eigen::Success)
    throw ArgumentError(fmt::format("{} line {}: the fix's covariance is not positive definite", x.source, x.line));
  if (x.rel_N.norm() > kMaxTrackingRangeM)
    throw ArgumentError(fmt::format("{} line {}: B's coil {:.4g} m from A's unit lies beyond a tracker's reach ({:g} m)",
                                    x.source, x.line, x.rel_N.norm(), kMaxTrackingRangeM));
  ConditioningFix out;
  FixLeg a, b;
  a.bore = 0, a.md_m = md_on(A, x.md_a, "md_a", x), a.turned_N = x.rel_N;
  a.random_attitude = x.attitude == RangingFix::Attitude::Station;
  b.bore = 1, b.md_m = md_on(B, x.md_b, "md_b", x), b.sign = -1.0;
  out.legs = {a, b};
  out.innovation_N = x.rel_N - (point_at_md(B.st, B.survey.position_N, b.md_m).position_N -
                                point_at_md(A.st, A.survey.position_N, a.md_m).position_N);
  const MdBracket at = md_bracket(A.st, a.md_m);
  const double var = A.omega_variance[at.w < 0.5 ? at.k0 : at.k1];
  const double shortening = x.rel_N.norm() * var / 2;  // |z| σ², σ² = var / 2
  const Vec3 u = x.rel_N.normalized();
  out.noise_N = x.rel_covariance_N + 3 * shortening * shortening * u * u.transpose() + floor_m * floor_m * Mat3::Identity();
  return out;
}

/// One bore conditioned: positions and covariances, the tie-on's dropped.
BorePath conditioned_bore(const BoreModel& X, const ConditionedShift& c, int used) {
  BorePath out;
  FusedPath fp;
  for (std::size_t k = X.prepended ? 1 : 0; k < X.st.size(); ++k) {
    fp.position_N.push_back(X.survey.position_N[k] - c.shift_N[k]);
    fp.covariance_N.push_back(X.survey.covariance_N[k] - c.reduction_N[k]);
  }
  fp.used = used;
  out.survey = X.survey;
  if (X.prepended) {
    out.survey.position_N.erase(out.survey.position_N.begin());
    out.survey.tvd_m.erase(out.survey.tvd_m.begin());
    out.survey.covariance_N.erase(out.survey.covariance_N.begin());
  }
  out.fused = std::move(fp);
  return out;
}

/// The constant-curvature turn from A's last station (direction t, right r, up) onto B's bit
/// (m.b_minus_a): its direction, dogleg and toolface; the angle of its arrival with B's hole
/// back from the bit (−t_B) is the stab-in.
void steer_of(const Vec3& t, const Vec3& r, const Vec3& up, const Vec3& t_b, Meeting& m) {
  const Vec3& d = m.b_minus_a;
  const double len = d.norm();
  if (!(len > 0)) return;
  m.steer_inclination_deg = rad2deg(std::acos(std::clamp(d.z() / len, -1.0, 1.0)));
  m.steer_azimuth_deg = rad2deg(wrap_2pi(std::atan2(d.y(), d.x())));
  const ConstantTurn c = constant_turn(t, r, up, d);
  m.dogleg_deg_per_30m = c.dogleg_deg_per_30m, m.toolface_deg = c.toolface_deg, m.turn = c.turn;
  m.stab_in_deg = rad2deg(std::acos(std::clamp(c.arrive_N.dot(-t_b), -1.0, 1.0)));
}

/// What the driller needs: B's last station − A's, fused and alone, in A's frame, the steer.
Meeting meeting_of(const BoreModel& A, const BoreModel& B, const Conditioning& c) {
  const std::size_t na = A.st.size() - 1, nb = B.st.size() - 1;
  Meeting m;
  Eigen::Matrix<double, 3, 6> D;
  D << -Mat3::Identity(), Mat3::Identity();
  m.b_minus_a_survey = B.survey.position_N[nb] - A.survey.position_N[na];
  m.covariance_survey = D * c.end_prior_N * D.transpose();
  m.b_minus_a = m.b_minus_a_survey - D * c.end_shift_N;
  m.covariance = m.covariance_survey - D * c.end_reduction_N * D.transpose();
  m.a_md_m = A.st[na].md_m, m.b_md_m = B.st[nb].md_m;
  m.a_md_text = A.st[na].md_text, m.b_md_text = B.st[nb].md_text;
  // A's direction at its last station: ahead, right, up; the steer onto B's last station.
  const BoreStation& la = A.st[na];
  const Vec3 t = bore_tangent(la.inclination_rad, la.azimuth_rad), r = bore_right(la.azimuth_rad), up = r.cross(t);
  const Vec3& d = m.b_minus_a;
  m.ahead_m = d.dot(t), m.right_m = d.dot(r), m.up_m = d.dot(up);
  const BoreStation& lb = B.st[nb];
  m.b_inclination_deg = rad2deg(lb.inclination_rad), m.b_azimuth_deg = rad2deg(wrap_2pi(lb.azimuth_rad));
  steer_of(t, r, up, bore_tangent(lb.inclination_rad, lb.azimuth_rad), m);
  m.words = fmt::format("B's bit {:.2f} m {}, {:.2f} m {}, {:.2f} m {}; steer toolface {:.0f}° ({}) at {:.1f}°/30 m; "
                        "stab-in {:.1f}° off B's hole",
                        std::abs(m.ahead_m), m.ahead_m >= 0 ? "ahead" : "behind", std::abs(m.right_m),
                        m.right_m >= 0 ? "right" : "left", std::abs(m.up_m), m.up_m >= 0 ? "high" : "low", m.toolface_deg,
                        m.turn, m.dogleg_deg_per_30m, m.stab_in_deg);
  return m;
}

/// The pre-test's verdict (each fix against the two surveys alone, fix_selection's step 1):
/// most fixes gross at once is one slip, not bad fixes: refused, with the shift along B's hole
/// they agree on (an md_b mis-entered: the coil's offset behind B's bit).
void refuse_a_slip(const BoreModel& B, const std::vector<RangingFix>& fixes, const Conditioning& c) {
  const std::size_t m = fixes.size();
  std::size_t passing = 0;
  std::vector<double> along_b;
  for (std::size_t f = 0; f < m; ++f) {
    passing += c.alone[f].chi2_probability >= c.summary.per_fix_probability ? 1 : 0;
    const Vec3 t = point_at_md(B.st, B.survey.position_N, std::clamp(fixes[f].md_b, B.st.front().md_m, B.st.back().md_m)).tangent_N;
    along_b.push_back(c.alone[f].residual_N.dot(t));
  }
  if (2 * passing >= m) return;
  std::nth_element(along_b.begin(), along_b.begin() + static_cast<std::ptrdiff_t>(m / 2), along_b.end());
  const double s = along_b[m / 2];
  throw InconsistentError(fmt::format(
      "{}: {} of {} ranging fixes lie beyond the two surveys' σ (the worst {:.1f}σ), a median {:.2f} m along B's hole "
      "from where the surveys put B's coil: md_b {:.2f} m too {} (the coil's offset behind B's bit)? both tie-ons in "
      "one frame?",
      fixes.front().source, m - passing, m,
      std::max_element(c.alone.begin(), c.alone.end(), [](const FixResult& a, const FixResult& b) { return a.normalised < b.normalised; })
          ->normalised,
      s, std::abs(s), s < 0 ? "large" : "small"));
}

}  // namespace

void IntersectOptions::validate() const {
  for (const TieOn* t : {&tie_on_a, &tie_on_b})
    if (!t->position_N.allFinite() || !std::isfinite(t->station.md_m) || !std::isfinite(t->station.azimuth_rad) ||
        !(t->station.inclination_rad >= 0 && t->station.inclination_rad <= kPi))
      throw ArgumentError("intersect: a tie-on must be finite, its inclination within 0…180°");
  if (!(fix_floor_m >= 0 && fix_floor_m < 1)) throw ArgumentError("intersect: the fixes' floor lies in [0, 1) m");
  if (!(outlier_probability > 0 && outlier_probability < 0.5))
    throw ArgumentError("intersect: the outlier probability lies in (0, 0.5)");
}


Intersection intersect_bores(const std::vector<BoreStation>& stations_a, const ErrorModel& model_a,
                             const std::vector<BoreStation>& stations_b, const ErrorModel& model_b,
                             const SiteReference& reference, const IntersectOptions& options,
                             const std::vector<RangingFix>& fixes) {
  options.validate();
  if (stations_a.size() < 2 || stations_b.size() < 2) throw ArgumentError("intersect: each bore needs two stations or more");
  if (fixes.empty()) throw ArgumentError("intersect: no ranging fix");
  const BoreModel A = bore_model(stations_a, model_a, reference, options.uncertainty_a, options.tie_on_a, "bore A's tie-on");
  const BoreModel B = bore_model(stations_b, model_b, reference, options.uncertainty_b, options.tie_on_b, "bore B's tie-on");
  std::vector<ConditioningFix> factors;
  for (const RangingFix& x : fixes) factors.push_back(factor_of(A, B, x, options.fix_floor_m));
  // Both bores on the one engine, the one outlier policy (fix_selection.hpp).
  ConditioningOptions co;
  co.false_alarm = options.outlier_probability;
  const Conditioning c =
      condition_on_fixes({ConditionedBore{&A.st, &A.terms}, ConditionedBore{&B.st, &B.terms}}, factors, co);
  refuse_a_slip(B, fixes, c);
  Intersection out;
  out.fixes = c.fixes;
  out.summary = c.summary;
  out.used = static_cast<int>(c.summary.used);
  if (out.used == 0 || 2 * c.summary.used < fixes.size()) {
    std::vector<double> off;
    for (const ConditioningFix& f : factors) off.push_back(f.innovation_N.norm());
    std::nth_element(off.begin(), off.begin() + static_cast<std::ptrdiff_t>(off.size() / 2), off.end());
    throw InconsistentError(fmt::format(
        "{}: {} of {} ranging fixes disagree with the two surveys and with each other beyond their σ; they lie a "
        "median {:.3g} m from where the surveys put them: are both tie-ons in one frame, the md of each bore its own?",
        fixes.front().source, fixes.size() - c.summary.used, fixes.size(), off[off.size() / 2]));
  }
  out.a = conditioned_bore(A, c.bores[0], out.used);
  out.b = conditioned_bore(B, c.bores[1], out.used);
  out.meeting = meeting_of(A, B, c);
  out.meeting.a_end_N = out.a.position_N().back();
  out.meeting.b_end_N = out.b.position_N().back();
  return out;
}

}  // namespace hddcal
