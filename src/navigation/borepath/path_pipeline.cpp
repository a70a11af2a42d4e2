#include "hddcal/navigation/borepath/path_pipeline.hpp"

#include <utility>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"

namespace hddcal {

namespace {

/// A tie-on's station within this (rad) of 180° from the first station's direction turns the
/// bore round: the arc between them is undefined (the readers' limit for a course).
constexpr double kMaxDoglegRad = kPi - 1e-6;
/// A tie-on this close (m) to the first station's md is at the first station.
constexpr double kSameMdM = 1e-9;

void validate_tie_on(const TieOn& t, const char* what) {
  const BoreStation& s = t.station;
  if (!std::isfinite(s.md_m) || !t.position_N.allFinite())
    throw ArgumentError(fmt::format("{}: its md and position must be finite numbers", what));
  if (!(s.inclination_rad >= 0 && s.inclination_rad <= kPi))
    throw ArgumentError(fmt::format("{}: an inclination lies in 0…180°", what));
  if (!std::isfinite(s.azimuth_rad)) throw ArgumentError(fmt::format("{}: its azimuth must be a finite number", what));
}

/// Removes the tie-on's station from the results.
void drop_first(PathUncertainty& u) {
  u.position_N.erase(u.position_N.begin());
  u.tvd_m.erase(u.tvd_m.begin());
  u.covariance_N.erase(u.covariance_N.begin());
  for (auto& c : u.source_covariance) c.erase(c.begin());
}

/// The median distance (m) between the coils and where the path from `origin_N` puts them, with
/// every md (the stations' and the fixes') stretched from the first station's by `scale`.
double median_fix_offset(const std::vector<BoreStation>& stations, const Eigen::Vector3d& origin_N,
                         const std::vector<PathFix>& fixes, double scale) {
  const double md0 = stations.front().md_m;
  std::vector<BoreStation> st = stations;
  for (auto& s : st) s.md_m = md0 + (s.md_m - md0) * scale;
  std::vector<Eigen::Vector3d> p = minimum_curvature(st);
  for (auto& q : p) q += origin_N;
  std::vector<double> off;
  for (const auto& f : fixes)
    off.push_back((point_at_md(st, p, md0 + (f.md_m - md0) * scale).position_N + f.rel_N - f.coil_N).norm());
  std::nth_element(off.begin(), off.begin() + static_cast<std::ptrdiff_t>(off.size() / 2), off.end());
  return off[off.size() / 2];
}

/// When fixes that disagree with the path fit it with its md read in the other unit (ft for m,
/// m for ft), says so: the stations' depth units and the reference's differ.
std::string length_unit_hint(const std::vector<BoreStation>& stations, const Eigen::Vector3d& origin_N,
                             const std::vector<PathFix>& fixes, const SiteReference& reference) {
  const double as_given = median_fix_offset(stations, origin_N, fixes, 1.0);
  const double to_m = reference.feet ? 1.0 / reference.feet_to_m : reference.feet_to_m;
  const double other = median_fix_offset(stations, origin_N, fixes, to_m);
  if (!(other < as_given / 5 && other < kMaxTrackingRangeM / 20)) return {};
  return fmt::format(" The fixes fit the path if its md were in {} (a median {:.3g} m off instead of {:.3g} m): are "
                     "the stations' and the fixes' md in the reference's depth units ({})?",
                     reference.feet ? "m" : "ft", other, as_given, reference.feet ? "ft" : "m");
}

}  // namespace

std::vector<BoreStation> stations_from_tie_on(const std::vector<BoreStation>& stations, const TieOn& t, const char* what,
                                              bool& prepended, std::optional<double> declination_rad) {
  const BoreStation& first = stations.front();
  if (t.station.md_m > first.md_m + kSameMdM)
    throw ArgumentError(fmt::format("{}: its md {:g} m lies beyond the first station's ({:g} m){}", what, t.station.md_m,
                                    first.md_m,
                                    t.station.md_m * 0.3048 <= first.md_m + kSameMdM
                                        ? fmt::format("; in ft? {:g} ft is {:g} m", t.station.md_m, t.station.md_m * 0.3048)
                                        : ""));
  prepended = t.station.md_m < first.md_m - kSameMdM;
  if (!prepended) return stations;
  const double dogleg = course_dogleg_rad(t.station, first);
  if (dogleg > kMaxDoglegRad)
    throw ArgumentError(fmt::format("{}: the course to the first station turns the bore round (a 180° dogleg)", what));
  // The first course bends as no drill string does: the tie-on's direction is not the bore's.
  // Where its azimuth is the first station's less the declination, it was given magnetic.
  if (course_beyond_dogleg_limit(t.station, first)) {
    const double course_m = first.md_m - t.station.md_m;
    std::string hint = "a mistyped angle, or the tie-on of another bore?";
    if (declination_rad && std::abs(*declination_rad) > deg2rad(0.5)) {
      BoreStation turned = t.station;
      turned.azimuth_rad = wrap_2pi(t.station.azimuth_rad + *declination_rad);
      if (!course_beyond_dogleg_limit(turned, first))
        hint = fmt::format("a magnetic azimuth given as true? the declination here is {:.1f}° ({:.1f}° true)",
                           rad2deg(*declination_rad), rad2deg(turned.azimuth_rad));
    }
    throw ArgumentError(fmt::format("{}: the course to the first station (md {:g} m) bends {:.1f}° in {:.3g} m "
                                    "({:.0f}°/30 m, beyond the {:.0f}°/30 m a drill string takes): {}",
                                    what, first.md_m, rad2deg(dogleg), course_m,
                                    rad2deg(dogleg) * 30.0 / std::max(course_m, kMinCourseForDoglegM), kMaxDoglegPer30mDeg,
                                    hint));
  }
  std::vector<BoreStation> out;
  out.reserve(stations.size() + 1);
  out.push_back(t.station);
  if (out.front().md_text.empty()) out.front().md_text = fmt::format("{:g}", t.station.md_m);
  out.insert(out.end(), stations.begin(), stations.end());
  return out;
}

namespace {

/// The stations from the tie-on (prepended where it lies before the first) and their survey.
struct Surveyed {
  std::vector<BoreStation> stations;
  PathUncertaintyOptions options;
  bool prepended = false;
  PathUncertainty survey;
};

Surveyed surveyed(const std::vector<BoreStation>& stations, const ErrorModel& model, const SiteReference& reference,
                  const BorePathOptions& options) {
  Surveyed s;
  s.options = options.uncertainty;
  s.stations = options.tie_on ? stations_from_tie_on(stations, *options.tie_on, "the tie-on", s.prepended,
                                                     reference.declination_rad)
                              : stations;
  s.options.origin_N = options.tie_on ? options.tie_on->position_N : Eigen::Vector3d::Zero();
  s.survey = path_uncertainty(s.stations, model, reference, s.options);
  return s;
}

}  // namespace

void BorePathOptions::validate() const {
  if (tie_on) validate_tie_on(*tie_on, "the tie-on");
  if (plan_tie_on) validate_tie_on(*plan_tie_on, "the plan's tie-on");
}

BorePath compute_bore_path(const std::vector<BoreStation>& stations, const ErrorModel& model,
                           const SiteReference& reference, const BorePathOptions& options,
                           const std::vector<BoreStation>& plan, const std::vector<PathFix>& fixes) {
  options.validate();
  options.fusion.validate();
  if (stations.size() < 2) throw ArgumentError("bore path: at least two stations");
  if (plan.size() == 1) throw ArgumentError("bore path: a plan needs at least two stations");
  BorePath out;
  auto [st, uo, prepended, survey] = surveyed(stations, model, reference, options);
  out.survey = std::move(survey);
  if (!fixes.empty()) {
    try {
      out.fused = fuse_fixes(st, out.survey, path_term_errors(st, model, reference, uo), fixes, options.fusion);
    } catch (const InconsistentError& e) {
      const std::string hint = length_unit_hint(st, uo.origin_N, fixes, reference);
      if (hint.empty()) throw;
      throw InconsistentError(e.what() + hint);
    }
    if (prepended) {
      out.fused->position_N.erase(out.fused->position_N.begin());
      out.fused->covariance_N.erase(out.fused->covariance_N.begin());
    }
  }
  if (prepended) drop_first(out.survey);
  if (plan.empty()) return out;

  bool plan_prepended = false;
  out.plan_stations = options.plan_tie_on ? stations_from_tie_on(plan, *options.plan_tie_on, "the plan's tie-on", plan_prepended)
                                          : plan;
  out.plan_N = minimum_curvature(out.plan_stations);
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  if (options.plan_tie_on) {
    shift = options.plan_tie_on->position_N;
  } else {
    // The plan's point at the survey's start lies where the survey starts.
    const double md = options.tie_on ? options.tie_on->station.md_m : stations.front().md_m;
    const Eigen::Vector3d at = options.tie_on ? options.tie_on->position_N : Eigen::Vector3d::Zero();
    shift = at - point_at_md(out.plan_stations, out.plan_N, md).position_N;
  }
  for (auto& p : out.plan_N) p += shift;
  out.deviations.reserve(stations.size());
  const PathLocator locator(out.plan_stations, out.plan_N);
  for (std::size_t k = 0; k < stations.size(); ++k)
    out.deviations.push_back(deviation_from_plan(locator, out.position_N()[k], out.covariance_N()[k]));
  return out;
}

std::optional<BorePath> extend_bore_path(const BorePath& path, const std::vector<BoreStation>& stations,
                                         const ErrorModel& model, const SiteReference& reference,
                                         const BorePathOptions& options, const std::vector<PathFix>& fixes) {
  options.validate();
  const std::size_t n_old = path.survey.position_N.size();
  if (stations.size() < n_old || n_old < 2) return std::nullopt;
  if (path.fused ? (!path.fused->tail || path.fused->fixes.size() > fixes.size()) : !fixes.empty()) return std::nullopt;
  BorePath out;
  auto [st, uo, prepended, survey] = surveyed(stations, model, reference, options);
  out.survey = std::move(survey);
  std::size_t moved = n_old;  // the first station the extension moves
  if (path.fused) {
    // The fused path of st (with the tie-on, where prepended) as fuse_fixes left it.
    FusedPath fused = *path.fused;
    if (prepended) fused.position_N.insert(fused.position_N.begin(), out.survey.position_N.front()),
                   fused.covariance_N.insert(fused.covariance_N.begin(), out.survey.covariance_N.front());
    const std::vector<PathTermErrors> terms = path_term_errors(st, model, reference, uo);
    if (!extend_fused_path(fused, st, out.survey, terms, fixes, options.fusion)) return std::nullopt;
    if (2 * static_cast<std::size_t>(fused.used) < fixes.size()) return std::nullopt;  // the fusion of the whole says why
    if (prepended) fused.position_N.erase(fused.position_N.begin()), fused.covariance_N.erase(fused.covariance_N.begin());
    out.fused = std::move(fused);
    moved = n_old - 1;
  }
  if (prepended) drop_first(out.survey);
  out.plan_stations = path.plan_stations;
  out.plan_N = path.plan_N;
  if (out.plan_N.size() < 2) return out;
  out.deviations.assign(path.deviations.begin(), path.deviations.begin() + static_cast<std::ptrdiff_t>(moved));
  const PathLocator locator(out.plan_stations, out.plan_N);
  for (std::size_t k = moved; k < stations.size(); ++k)
    out.deviations.push_back(deviation_from_plan(locator, out.position_N()[k], out.covariance_N()[k]));
  return out;
}

}  // namespace hddcal
