#include "hddcal/navigation/borepath/separation.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/navigation/borepath/bore_path.hpp"
#include "hddcal/navigation/borepath/path_pipeline.hpp"

namespace hddcal {

void SeparationOptions::validate() const {
  if (!(k > 0 && std::isfinite(k))) throw ArgumentError("separation: k must be > 0");
  for (double v : {surface_margin_m, sigma_pa_m, radius_reference_m, radius_offset_m})
    if (!(v >= 0 && std::isfinite(v))) throw ArgumentError("separation: a margin, σ or radius must be finite and ≥ 0");
}

std::vector<SeparationRow> separation(const std::vector<BoreStation>& rs, const BorePath& r,
                                      const std::vector<BoreStation>& os, const BorePath& o,
                                      const SeparationOptions& options) {
  options.validate();
  const auto& rp = r.survey.position_N;
  const auto& op = o.survey.position_N;
  if (rs.size() != rp.size() || os.size() != op.size() || os.size() < 2)
    throw ArgumentError("separation: each path with one position per station, the offset of two stations or more");
  std::vector<SeparationRow> out;
  for (std::size_t k = 0; k < rs.size(); ++k) {
    const PathPoint q = closest_point(os, op, rp[k]);
    // The offset's covariance at q: linear in md between its neighbouring stations.
    const MdBracket j = md_bracket(os, q.md_m);
    const Eigen::Matrix3d Co = (1 - j.w) * o.survey.covariance_N[j.k0] + j.w * o.survey.covariance_N[j.k1];
    const Eigen::Vector3d d = q.position_N - rp[k];
    SeparationRow row;
    row.md_m = rs[k].md_m;
    row.offset_md_m = q.md_m;
    row.distance_m = d.norm();
    const Eigen::Vector3d u = row.distance_m > 0 ? Eigen::Vector3d(d / row.distance_m) : Eigen::Vector3d::UnitZ();
    row.sigma_s_m = std::sqrt(std::max(0.0, u.dot(r.survey.covariance_N[k] * u) + u.dot(Co * u)));
    row.separation_factor = (row.distance_m - options.radius_reference_m - options.radius_offset_m - options.surface_margin_m) /
                            (options.k * std::hypot(row.sigma_s_m, options.sigma_pa_m));
    out.push_back(row);
  }
  return out;
}

KickOff kick_off(const std::vector<BoreStation>& st, const std::vector<Eigen::Vector3d>& p, double md) {
  constexpr double kSameMdM = 1e-6;  // a station at the kick-off itself
  if (st.size() != p.size() || st.size() < 2) throw ArgumentError("kick-off: the parent with one position per station, two or more");
  if (!(md >= st.front().md_m - kSameMdM && md < st.back().md_m - kSameMdM))
    throw ArgumentError(fmt::format("kick-off md {} m lies outside the parent's stations ({} to {} m)", md,
                                    st.front().md_m, st.back().md_m));
  KickOff out;
  std::size_t k = 0;
  while (st[k].md_m < md - kSameMdM) ++k;
  if (std::abs(st[k].md_m - md) <= kSameMdM) {
    out.tie_on = TieOn{st[k], p[k]};
  } else {
    const PathPoint q = point_at_md(st, p, md);
    const Eigen::Vector3d& t = q.tangent_N;
    BoreStation s{md, std::acos(std::clamp(t.z(), -1.0, 1.0)), wrap_2pi(std::atan2(t.y(), t.x())), ""};
    out.tie_on = TieOn{s, q.position_N};
    out.stations.push_back(s);
  }
  out.first = k;
  out.stations.insert(out.stations.end(), st.begin() + static_cast<std::ptrdiff_t>(k), st.end());
  return out;
}

namespace {

BorePath well_path(const std::vector<BoreStation>& st, const ErrorModel& model, const SiteReference& site, const TieOn& tie) {
  BorePathOptions o;
  o.uncertainty = options_for(model);
  o.uncertainty.per_source = false;
  o.tie_on = tie;
  return compute_bore_path(st, model, site, o);
}

}  // namespace

WellSeparation separate_wells(const std::vector<BoreStation>& reference, const ErrorModel& reference_model,
                              const TieOn& reference_tie_on, const std::vector<BoreStation>& offset,
                              const ErrorModel& offset_model, const TieOn& offset_tie_on, const SiteReference& site,
                              std::optional<double> kick_off_md_m, const SeparationOptions& options) {
  options.validate();
  WellSeparation out{reference, {}};
  BorePath r = well_path(reference, reference_model, site, reference_tie_on);
  const BorePath o = well_path(offset, offset_model, site, offset_tie_on);
  if (kick_off_md_m) {
    // A sidetrack: both wells' uncertainty zero at the kick-off, the reference's path again from there.
    KickOff k = kick_off(reference, r.survey.position_N, *kick_off_md_m);
    r = well_path(k.stations, reference_model, site, k.tie_on);
    out.reference_stations = std::move(k.stations);
  }
  out.rows = separation(out.reference_stations, r, offset, o, options);
  return out;
}

}  // namespace hddcal
