#include "hddcal/navigation/borepath/path_fusion.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <string>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/navigation/borepath/bore_path.hpp"
#include "hddcal/navigation/borepath/path_conditioning.hpp"

namespace hddcal {

namespace {

using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;

/// A fix's md within the stations' (an md within kMdRoundingM of an end is that end), or
/// refused at its cell.
double md_on_path(const std::vector<BoreStation>& st, const PathFix& f) {
  const double md0 = st.front().md_m, md1 = st.back().md_m;
  if (!(f.md_m >= md0 - kMdRoundingM && f.md_m <= md1 + kMdRoundingM)) {
    const std::string what = fmt::format("the fix's md {} lies outside the stations' ({:g} to {:g} m)",
                                         f.md_text.empty() ? fmt::format("{:g}", f.md_m) : f.md_text, md0, md1);
    if (!f.source.empty()) throw InputError(f.source, static_cast<std::size_t>(f.line), static_cast<std::size_t>(f.md_column), what);
    throw ArgumentError(what);
  }
  return std::clamp(f.md_m, md0, md1);
}

/// A coil fix as the conditioning's factor: z = p_survey(md) + rel − c = δr(md) + ω(md) × rel + n,
/// n of the tracker's covariance and the coil's own σ.
ConditioningFix factor_of(const std::vector<BoreStation>& st, const std::vector<Vec3>& position_N, const PathFix& f) {
  ConditioningFix out;
  FixLeg leg;
  leg.md_m = md_on_path(st, f);
  leg.turned_N = f.rel_N;
  out.legs.push_back(leg);
  out.noise_N = f.rel_covariance_N + f.coil_sigma_m * f.coil_sigma_m * Mat3::Identity();
  out.innovation_N = point_at_md(st, position_N, f.md_m).position_N + f.rel_N - f.coil_N;
  return out;
}

void check_fix(const PathFix& f) {
  const std::string where = f.line ? fmt::format("fix on line {}", f.line) : std::string("fix");
  if (!f.coil_N.allFinite() || !f.rel_N.allFinite() || !f.rel_covariance_N.allFinite() || !std::isfinite(f.md_m))
    throw ArgumentError(fmt::format("{}: its positions and covariance must be finite", where));
  if (!(f.coil_sigma_m >= 0)) throw ArgumentError(fmt::format("{}: the coil's σ must be ≥ 0", where));
  if (f.rel_N.norm() > kMaxTrackingRangeM)
    throw ArgumentError(fmt::format("{}: the coil {:.4g} m from the unit lies beyond a tracker's reach ({:g} m)", where,
                                    f.rel_N.norm(), kMaxTrackingRangeM));
  const Mat3 R = f.rel_covariance_N + f.coil_sigma_m * f.coil_sigma_m * Mat3::Identity();
  Eigen::LLT<Mat3> llt(0.5 * (R + R.transpose()));
  if (llt.info() != Eigen::Success || !(R.diagonal().minCoeff() > 0))
    throw ArgumentError(fmt::format("{}: its covariance is not positive definite", where));
}

/// The likely cause when most fixes disagree with the survey and with each other.
std::string disagreement_cause(const std::vector<PathFix>& fixes, const std::vector<FixResult>& results) {
  std::vector<double> off, rel;
  for (std::size_t f = 0; f < fixes.size(); ++f) off.push_back(results[f].residual_N.norm()), rel.push_back(fixes[f].rel_N.norm());
  std::sort(off.begin(), off.end());
  const double median = off[off.size() / 2];
  return fmt::format("they lie a median {:.3g} m from where the survey puts them: are the fixes and the path in one "
                     "frame (the path from its tie-on, the coils' positions from the same origin), the lengths in one "
                     "unit (m), and the survey's error model not too narrow?",
                     median);
}

}  // namespace

void FusionOptions::validate() const {
  if (!(outlier_probability > 0 && outlier_probability < 0.5))
    throw ArgumentError("the outlier probability of a fix must lie in (0, 0.5)");
}


FusedPath fuse_fixes(const std::vector<BoreStation>& st, const PathUncertainty& survey,
                     const std::vector<PathTermErrors>& terms, const std::vector<PathFix>& fixes,
                     const FusionOptions& options) {
  options.validate();
  const std::size_t n = st.size();
  if (n < 2 || survey.position_N.size() != n || survey.covariance_N.size() != n)
    throw ArgumentError("fuse_fixes: the survey is not of these stations");
  FusedPath out{survey.position_N, survey.covariance_N, std::vector<FixResult>(fixes.size()), 0, {}, {}};
  if (fixes.empty()) return out;
  for (const auto& f : fixes) check_fix(f);
  std::vector<ConditioningFix> factors;
  for (const auto& f : fixes) factors.push_back(factor_of(st, survey.position_N, f));
  ConditioningOptions co;
  co.false_alarm = options.outlier_probability;
  co.stop = options.stop;
  Conditioning c = condition_on_fixes({ConditionedBore{&st, &terms}}, factors, co);
  out.summary = c.summary;
  out.fixes = std::move(c.fixes);
  out.tail = std::move(c.tails.front());
  for (const auto& r : out.fixes) out.used += r.used ? 1 : 0;
  if (2 * static_cast<std::size_t>(out.used) < fixes.size() || out.used == 0)
    throw InconsistentError(fmt::format("{} of {} coil fixes disagree with the survey and with each other beyond "
                                        "their σ (χ²(3) probability below {:.2g} each); {}",
                                        fixes.size() - static_cast<std::size_t>(out.used), fixes.size(),
                                        out.summary.per_fix_probability, disagreement_cause(fixes, out.fixes)));
  for (std::size_t k = 0; k < n; ++k) {
    out.position_N[k] -= c.bores[0].shift_N[k];
    out.covariance_N[k] -= c.bores[0].reduction_N[k];
  }
  return out;
}

bool extend_fused_path(FusedPath& fused, const std::vector<BoreStation>& st, const PathUncertainty& survey,
                       const std::vector<PathTermErrors>& terms, const std::vector<PathFix>& fixes,
                       const FusionOptions& options) {
  options.validate();
  const std::size_t n = st.size(), m0 = fused.fixes.size();
  if (!fused.tail || fused.tail->station >= n || fixes.size() < m0 || survey.position_N.size() != n) return false;
  const std::size_t k0 = fused.tail->station;
  if (fused.position_N.size() != k0 + 1) return false;
  std::vector<ConditioningFix> factors;
  for (std::size_t f = m0; f < fixes.size(); ++f) {
    check_fix(fixes[f]);
    if (fixes[f].md_m < st[k0].md_m) return false;  // behind the tail: the whole fused again
    factors.push_back(factor_of(st, survey.position_N, fixes[f]));
  }
  ConditionedTail tail = *fused.tail;
  const TailExtension more = extend_conditioning(tail, ConditionedBore{&st, &terms}, factors,
                                                 per_fix_probability(options.outlier_probability, fixes.size()));
  // The tail's station again (a fix there moves it), then the new ones.
  fused.position_N.pop_back(), fused.covariance_N.pop_back();
  for (std::size_t i = 0; i < more.stations.shift_N.size(); ++i) {
    fused.position_N.push_back(survey.position_N[k0 + i] - more.stations.shift_N[i]);
    fused.covariance_N.push_back(survey.covariance_N[k0 + i] - more.stations.reduction_N[i]);
  }
  for (const FixResult& r : more.fixes) {
    fused.fixes.push_back(r);
    fused.used += r.used ? 1 : 0;
  }
  fused.tail = std::move(tail);
  return true;
}

}  // namespace hddcal
