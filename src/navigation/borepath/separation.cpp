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
  if (!(stop_below > 0 && caution_below >= stop_below && std::isfinite(caution_below)))
    throw ArgumentError("separation: the levels as 0 < stop ≤ caution");
  if (!(sample_m > 0 && sample_m <= 100)) throw ArgumentError("separation: the sampling within (0, 100] m");
}

const char* to_string(SeparationLevel l) {
  switch (l) {
    case SeparationLevel::Stop: return "stop";
    case SeparationLevel::Caution: return "caution";
    case SeparationLevel::Clear: return "clear";
  }
  return "?";
}

namespace {

/// The reference's point at `md_m` against the offset's closest point: one row (its kind set by
/// the caller).
SeparationRow row_at(const WellArcs& ref, const ArcIndex& offset, double md, const SeparationOptions& o) {
  const WellPoint p = well_point(ref, md);
  const WellPoint q = offset.nearest(p.position_N);
  const Eigen::Vector3d d = q.position_N - p.position_N;
  SeparationRow row;
  row.md_m = p.md_m;
  row.offset_md_m = q.md_m;
  row.distance_m = d.norm();
  row.clearance_m = row.distance_m - o.radius_reference_m - o.radius_offset_m;
  const Eigen::Vector3d u = row.distance_m > 0 ? Eigen::Vector3d(d / row.distance_m) : Eigen::Vector3d::UnitZ();
  row.sigma_s_m = std::sqrt(std::max(0.0, u.dot(p.covariance_N * u) + u.dot(q.covariance_N * u)));
  row.separation_factor = (row.clearance_m - o.surface_margin_m) / (o.k * std::hypot(row.sigma_s_m, o.sigma_pa_m));
  row.level = row.separation_factor < o.stop_below      ? SeparationLevel::Stop
              : row.separation_factor < o.caution_below ? SeparationLevel::Caution
                                                        : SeparationLevel::Clear;
  // The clock around the reference's axis: from its high side, clockwise looking down-hole.
  const Eigen::Vector3d& t = p.tangent_N;
  const double inc = std::acos(std::clamp(t.z(), -1.0, 1.0)), az = std::atan2(t.y(), t.x());
  const Eigen::Vector3d h = bore_high_side(inc, az), r = bore_right(az);
  row.highside_deg = wrap_2pi(std::atan2(u.dot(r), u.dot(h))) / kDeg;
  // In words: each of the two that carries a third of the distance or more.
  std::string words;
  if (std::abs(u.z()) >= 1.0 / 3) words = u.z() < 0 ? "above" : "below";
  if (std::abs(u.dot(r)) >= 1.0 / 3) words += std::string(words.empty() ? "" : " ") + (u.dot(r) > 0 ? "right" : "left");
  if (words.empty()) words = u.dot(t) > 0 ? "ahead" : "behind";
  row.direction = words;
  return row;
}

/// The md in [a, b] where the SF is least, by a golden-section search (unimodal within a
/// bracket of two samples each side of a sampled minimum).
double least_sf_md(const WellArcs& ref, const ArcIndex& offset, double a, double b, const SeparationOptions& o) {
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  const auto sf = [&](double md) { return row_at(ref, offset, md, o).separation_factor; };
  double c = b - g * (b - a), d = a + g * (b - a), fc = sf(c), fd = sf(d);
  for (int it = 0; it < 60 && b - a > 1e-4; ++it) {
    if (fc < fd) b = d, d = c, fd = fc, c = b - g * (b - a), fc = sf(c);
    else a = c, c = d, fc = fd, d = a + g * (b - a), fd = sf(d);
  }
  return 0.5 * (a + b);
}

}  // namespace

std::vector<SeparationRow> separation(const WellArcs& ref, const WellArcs& off, const SeparationOptions& o) {
  o.validate();
  if (ref.stations.size() < 2 || off.stations.size() < 2)
    throw ArgumentError("separation: each well of two points or more (a tie-on and a station)");
  const ArcIndex offset(off);
  // The reference sampled along every course (its first too), the stations among the samples:
  // each station's row is its sample's.
  struct Sample {
    double md, sf;
  };
  std::vector<Sample> samples;
  std::vector<SeparationRow> out;
  const auto& st = ref.stations;
  for (std::size_t k = 0; k < st.size(); ++k) {
    if (k > 0) {
      const double length = st[k].md_m - st[k - 1].md_m;
      const int n = std::max(1, static_cast<int>(std::ceil(length / o.sample_m)));
      for (int j = 1; j < n; ++j) {
        const double md = st[k - 1].md_m + length * j / n;
        samples.push_back({md, row_at(ref, offset, md, o).separation_factor});
      }
    }
    SeparationRow row = row_at(ref, offset, st[k].md_m, o);
    samples.push_back({st[k].md_m, row.separation_factor});
    if (k >= ref.first_station) out.push_back(std::move(row));
  }
  // Each local minimum of the samples refined between its neighbours; a row of its own where it
  // lies between stations (beyond 1 mm of one) and below the stations' rows there.
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const bool below_prev = i == 0 || samples[i].sf <= samples[i - 1].sf;
    const bool below_next = i + 1 == samples.size() || samples[i].sf <= samples[i + 1].sf;
    if (!below_prev || !below_next) continue;
    const double a = samples[i > 0 ? i - 1 : i].md, b = samples[i + 1 < samples.size() ? i + 1 : i].md;
    if (!(b > a)) continue;
    const double md = least_sf_md(ref, offset, a, b, o);
    SeparationRow r = row_at(ref, offset, md, o);
    if (!(r.separation_factor < samples[i].sf)) continue;  // the sample is the minimum
    const bool at_station = std::any_of(st.begin() + static_cast<std::ptrdiff_t>(ref.first_station), st.end(),
                                        [&](const BoreStation& s) { return std::abs(s.md_m - md) <= kMdRoundingM; });
    if (at_station) continue;
    r.kind = SeparationRow::Kind::Minimum;
    out.push_back(std::move(r));
  }
  std::stable_sort(out.begin(), out.end(), [](const SeparationRow& x, const SeparationRow& y) { return x.md_m < y.md_m; });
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
  WellSeparation out{reference, {}, {}, {}};
  BorePath r = well_path(reference, reference_model, site, reference_tie_on);
  TieOn ref_tie = reference_tie_on;
  const BorePath o = well_path(offset, offset_model, site, offset_tie_on);
  if (kick_off_md_m) {
    // A sidetrack: both wells' uncertainty zero at the kick-off, the reference's path again from there.
    KickOff k = kick_off(reference, r.survey.position_N, *kick_off_md_m);
    r = well_path(k.stations, reference_model, site, k.tie_on);
    ref_tie = k.tie_on;
    out.reference_stations = std::move(k.stations);
  }
  out.reference = well_arcs(out.reference_stations, r, ref_tie);
  out.offset = well_arcs(offset, o, offset_tie_on);
  out.rows = separation(out.reference, out.offset, options);
  return out;
}

namespace {
/// The reference well from its stations (its path under its model from its tie-on) against an
/// offset's arcs.
WellSeparation against_reference(const std::vector<BoreStation>& reference, const ErrorModel& model, const TieOn& tie_on,
                                 const SiteReference& site, WellArcs offset, const SeparationOptions& options) {
  options.validate();
  WellSeparation out{reference, {}, well_arcs(reference, well_path(reference, model, site, tie_on), tie_on), std::move(offset)};
  out.rows = separation(out.reference, out.offset, options);
  return out;
}
}  // namespace

WellSeparation separate_from_line(const std::vector<BoreStation>& reference, const ErrorModel& model,
                                              const TieOn& tie_on, const SiteReference& site, const AsBuiltLine& line,
                                              const SeparationOptions& options) {
  return against_reference(reference, model, tie_on, site, polyline_arcs(line), options);
}

WellSeparation separate_from_path(const std::vector<BoreStation>& reference, const ErrorModel& model,
                                              const TieOn& tie_on, const SiteReference& site, const WrittenPath& path,
                                              const SeparationOptions& options) {
  return against_reference(reference, model, tie_on, site, well_arcs(path), options);
}

}  // namespace hddcal
