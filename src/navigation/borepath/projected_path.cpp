#include "hddcal/navigation/borepath/projected_path.hpp"

#include <GeographicLib/Geodesic.hpp>
#include <fmt/format.h>
#include <proj.h>

#include <Eigen/Dense>
#include <cmath>
#include <memory>
#include <string>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"

namespace hddcal {

namespace {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;

struct ContextDeleter {
  void operator()(PJ_CONTEXT* c) const { proj_context_destroy(c); }
};
struct PjDeleter {
  void operator()(PJ* p) const { proj_destroy(p); }
};
using Context = std::unique_ptr<PJ_CONTEXT, ContextDeleter>;
using Pj = std::unique_ptr<PJ, PjDeleter>;

/// PROJ's objects for one CRS: the CRS itself and WGS84 ↔ grid, longitude and easting first.
struct Projection {
  Context ctx{proj_context_create()};
  Pj crs, to_grid;
  /// The projection alone: the CRS's own geographic coordinates (its datum, its ellipsoid a, f)
  /// ↔ grid, no datum shift.
  Pj native;
  double a = 0.0, f = 0.0;
  std::string name, unit;
  double unit_to_m = 1.0;
  std::optional<int> epsg;

  std::string error() const { return proj_context_errno_string(ctx.get(), proj_context_errno(ctx.get())); }

  /// (E, N) in the CRS's unit of WGS84 (lon, lat) in degrees; ArgumentError where PROJ cannot.
  Vec2 forward(const Vec2& lonlat) const {
    const PJ_COORD c = proj_trans(to_grid.get(), PJ_FWD, proj_coord(lonlat.x(), lonlat.y(), 0, 0));
    if (!std::isfinite(c.xy.x) || !std::isfinite(c.xy.y) || std::abs(c.xy.x) > 1e20)
      throw ArgumentError(fmt::format("{:.8f}°, {:.8f}° lies outside what {} can place", lonlat.y(), lonlat.x(), name));
    return {c.xy.x, c.xy.y};
  }
  /// (E, N) of (lon, lat) in the CRS's own datum.
  Vec2 forward_native(const Vec2& lonlat) const {
    const PJ_COORD c = proj_trans(native.get(), PJ_FWD, proj_coord(lonlat.x(), lonlat.y(), 0, 0));
    return {c.xy.x, c.xy.y};
  }
  Vec2 inverse_native(const Vec2& en) const {
    const PJ_COORD c = proj_trans(native.get(), PJ_INV, proj_coord(en.x(), en.y(), 0, 0));
    if (!std::isfinite(c.lp.lam) || !std::isfinite(c.lp.phi))
      throw ArgumentError(fmt::format("{:.3f}, {:.3f} lies outside what {} can place", en.x(), en.y(), name));
    return {c.lp.lam, c.lp.phi};
  }
  /// WGS84 (lon, lat) in degrees of (E, N) in the CRS's unit.
  Vec2 inverse(const Vec2& en) const {
    const PJ_COORD c = proj_trans(to_grid.get(), PJ_INV, proj_coord(en.x(), en.y(), 0, 0));
    if (!std::isfinite(c.lp.lam) || !std::isfinite(c.lp.phi) || std::abs(c.lp.phi) > 90)
      throw ArgumentError(fmt::format("{:.3f}, {:.3f} lies outside what {} can place", en.x(), en.y(), name));
    return {c.lp.lam, c.lp.phi};
  }
};

/// The grid's unit as a column names it, from the CRS's first axis.
void unit_of(Projection& p) {
  const Pj cs(proj_crs_get_coordinate_system(p.ctx.get(), p.crs.get()));
  const char* unit_name = nullptr;
  double factor = 0.0;
  if (!cs || !proj_cs_get_axis_info(p.ctx.get(), cs.get(), 0, nullptr, nullptr, nullptr, &factor, &unit_name, nullptr, nullptr))
    throw ArgumentError(fmt::format("{}: PROJ gives no unit of its axes", p.name));
  p.unit_to_m = factor;
  if (std::abs(factor - 1.0) < 1e-12) p.unit = "m";
  else if (std::abs(factor - 0.3048) < 1e-12) p.unit = "ft";
  else if (std::abs(factor - 1200.0 / 3937.0) < 1e-12) p.unit = "us_ft";
  else
    throw ArgumentError(fmt::format("{}: its unit '{}' ({} m) is none of metre, foot, US survey foot", p.name,
                                    unit_name ? unit_name : "?", factor));
}

Projection projection_of(const std::string& crs) {
  Projection p;
  proj_log_level(p.ctx.get(), PJ_LOG_NONE);
  p.crs.reset(proj_create(p.ctx.get(), crs.c_str()));
  if (!p.crs) throw ArgumentError(fmt::format("the CRS '{}': PROJ does not know it ({})", crs, p.error()));
  p.name = proj_get_name(p.crs.get()) ? proj_get_name(p.crs.get()) : crs;
  if (proj_get_type(p.crs.get()) != PJ_TYPE_PROJECTED_CRS)
    throw ArgumentError(fmt::format("the CRS '{}' ({}) is not a projected one: a grid of eastings and northings is needed",
                                    crs, p.name));
  const char* auth = proj_get_id_auth_name(p.crs.get(), 0);
  const char* code = proj_get_id_code(p.crs.get(), 0);
  if (auth && code && std::string(auth) == "EPSG") p.epsg = std::atoi(code);
  unit_of(p);
  const Pj raw(proj_create_crs_to_crs(p.ctx.get(), "EPSG:4326", crs.c_str(), nullptr));
  if (!raw) throw ArgumentError(fmt::format("the CRS '{}': PROJ cannot transform WGS84 to it ({})", crs, p.error()));
  p.to_grid.reset(proj_normalize_for_visualization(p.ctx.get(), raw.get()));
  if (!p.to_grid) throw ArgumentError(fmt::format("the CRS '{}': {}", crs, p.error()));
  const Pj geodetic(proj_crs_get_geodetic_crs(p.ctx.get(), p.crs.get()));
  const Pj ellipsoid(geodetic ? proj_get_ellipsoid(p.ctx.get(), geodetic.get()) : nullptr);
  double b = 0.0, inv_f = 0.0;
  int computed = 0;
  if (!ellipsoid || !proj_ellipsoid_get_parameters(p.ctx.get(), ellipsoid.get(), &p.a, &b, &computed, &inv_f))
    throw ArgumentError(fmt::format("the CRS '{}': PROJ gives no ellipsoid ({})", crs, p.error()));
  p.f = inv_f > 0 ? 1.0 / inv_f : 1.0 - b / p.a;
  const Pj conversion(proj_create_crs_to_crs_from_pj(p.ctx.get(), geodetic.get(), p.crs.get(), nullptr, nullptr));
  if (!conversion) throw ArgumentError(fmt::format("the CRS '{}': {}", crs, p.error()));
  p.native.reset(proj_normalize_for_visualization(p.ctx.get(), conversion.get()));
  if (!p.native) throw ArgumentError(fmt::format("the CRS '{}': {}", crs, p.error()));
  return p;
}

/// The ground-to-grid Jacobian at the grid point `en`: a step (north, east) in metres on the
/// ground to (easting, northing) in metres on the grid, by central differences of the
/// projection alone (on the CRS's own ellipsoid, as its point scale and convergence are
/// defined; a datum shift's own scale and rotation are no part of them) over geodesic steps of
/// ±10 m on that ellipsoid.
Mat2 jacobian_at(const Projection& p, const Vec2& en) {
  const GeographicLib::Geodesic g(p.a, p.f);
  const Vec2 ll = p.inverse_native(en);
  const double h = 10.0;
  Mat2 J;
  for (int c = 0; c < 2; ++c) {
    const double azimuth = c == 0 ? 0.0 : 90.0;
    double lat1, lon1, lat2, lon2;
    g.Direct(ll.y(), ll.x(), azimuth, h, lat1, lon1);
    g.Direct(ll.y(), ll.x(), azimuth, -h, lat2, lon2);
    J.col(c) = (p.forward_native({lon1, lat1}) - p.forward_native({lon2, lat2})) * (p.unit_to_m / (2 * h));
  }
  return J;
}

/// R / (R + h): R the ellipsoid's Gaussian radius √(M N) at the latitude.
double elevation_factor_at(const Projection& p, double lat_deg, double h_m) {
  const double e2 = p.f * (2 - p.f), s = std::sin(deg2rad(lat_deg)), w = 1 - e2 * s * s;
  const double R = std::sqrt(p.a / std::sqrt(w) * p.a * (1 - e2) / (w * std::sqrt(w)));
  return R / (R + h_m);
}

}  // namespace

void ProjectionOptions::validate() const {
  if (crs.empty()) throw ArgumentError("a CRS is needed (EPSG:CODE)");
  if (entry_grid.has_value() == entry_geographic.has_value())
    throw ArgumentError("the entry: on the grid (easting, northing, elevation) or in WGS84 (latitude, longitude, elevation), one of them");
  const Eigen::Vector3d& e = entry_grid ? *entry_grid : *entry_geographic;
  if (!e.allFinite()) throw ArgumentError("the entry's coordinates must be finite");
  if (entry_geographic && !(std::abs(e.x()) <= 90 && std::abs(e.y()) <= 180))
    throw ArgumentError("the entry's latitude lies within ±90°, its longitude within ±180°");
  if (std::abs(e.z()) > 10000) throw ArgumentError("the entry's elevation lies within ±10 km");
  if (convergence_rad && !(std::abs(*convergence_rad) < deg2rad(10)))
    throw ArgumentError("a grid convergence lies within ±10°");
  if (!(band_probability > 0 && band_probability < 1)) throw ArgumentError("the band's probability lies in (0, 1)");
}

ProjectedPath place_path(const WrittenPath& path, const ProjectionOptions& o) {
  o.validate();
  const Projection p = projection_of(o.crs);
  ProjectedPath out;
  out.crs = o.crs, out.crs_name = p.name, out.epsg = p.epsg, out.unit = p.unit, out.unit_to_m = p.unit_to_m;
  out.band_probability = o.band_probability;
  Vec2 entry_en, entry_lonlat;
  if (o.entry_grid) {
    entry_en = o.entry_grid->head<2>();
    entry_lonlat = p.inverse(entry_en);
  } else {
    entry_lonlat = {o.entry_geographic->y(), o.entry_geographic->x()};
    entry_en = p.forward(entry_lonlat);
  }
  out.entry_easting = entry_en.x(), out.entry_northing = entry_en.y();
  out.entry_elevation_m = (o.entry_grid ? *o.entry_grid : *o.entry_geographic).z();
  out.entry_latitude_deg = entry_lonlat.y(), out.entry_longitude_deg = entry_lonlat.x();
  Mat2 J = jacobian_at(p, entry_en);
  out.point_scale = std::sqrt(std::abs(J.determinant()));
  out.projection_convergence_rad = std::atan2(-J(0, 0), J(1, 0));
  out.convergence_rad = o.convergence_rad.value_or(out.projection_convergence_rad);
  if (o.convergence_rad) {  // the same scale, turned by the given convergence
    const double g = *o.convergence_rad;
    J << -std::sin(g), std::cos(g), std::cos(g), std::sin(g);
    J *= out.point_scale;
  }
  out.elevation_factor = o.elevation_factor ? elevation_factor_at(p, entry_lonlat.y(), out.entry_elevation_m) : 1.0;
  const Mat2 to_grid = J * (out.elevation_factor / p.unit_to_m);
  const double q = -2.0 * std::log(1.0 - o.band_probability);  // χ²(2) quantile
  const auto grid = [&](const Vec2& ne) -> Vec2 { return entry_en + to_grid * ne; };
  for (std::size_t k = 0; k < path.stations.size(); ++k) {
    ProjectedStation s;
    s.md_m = path.stations[k].md_m;
    s.local_N = path.position_N[k];
    const Vec2 ne = s.local_N.head<2>();
    const Vec2 en = grid(ne);
    s.easting = en.x(), s.northing = en.y();
    s.elevation_m = out.entry_elevation_m - s.local_N.z();
    const Vec2 ll = p.inverse(en);
    s.longitude_deg = ll.x(), s.latitude_deg = ll.y();
    const double az = path.stations[k].azimuth_rad;
    const Vec2 right(-std::sin(az), std::cos(az));
    s.band_half_width_m = std::sqrt(q * std::max(0.0, right.dot(path.covariance_N[k].topLeftCorner<2, 2>() * right)));
    s.right_grid = grid(ne + s.band_half_width_m * right);
    s.left_grid = grid(ne - s.band_half_width_m * right);
    s.right_lonlat = p.inverse(s.right_grid);
    s.left_lonlat = p.inverse(s.left_grid);
    out.stations.push_back(s);
  }
  return out;
}

}  // namespace hddcal
