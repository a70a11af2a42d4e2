// A bore path placed in a project's coordinate reference system (docs/as-built.md): the local
// path (true north, east, TVD from the path frame's origin, m) turned and scaled onto the grid
// of a projected CRS with PROJ (https://proj.org), elevations from the entry's.
//
// At the entry the projection's own Jacobian, from PROJ's forward transformation of two points
// 10 m either side of the entry along its meridian and its parallel (the ground steps by
// GeographicLib's geodesic on WGS84), maps a ground step (north, east, m) to a grid step:
// for a conformal projection J = k R(γ), k the point scale factor and γ the grid convergence
// (grid azimuth = true azimuth − γ). Each station's grid position is the entry's plus
// J (n, e) times the elevation factor R / (R + h) (R the ellipsoid's Gaussian radius at the
// entry, h the entry's elevation): ground distances reduced to the grid, the surveyor's combined
// scale factor. Its elevation is the entry's less its TVD. Latitude and longitude (WGS84) come
// from PROJ's inverse of the grid position, as `cs2cs CRS EPSG:4326` gives them.
//
// The convergence and scale are the entry's: along a bore of length d they change by
// d tan φ / R (3·10⁻⁴ rad over 2 km at 45°), which moves its far end by d² tan φ / (2R) at most
// (0.3 m at 2 km): the frame of a minimum-curvature path is itself that of the entry.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "hddcal/core/written_path.hpp"

namespace hddcal {

struct ProjectionOptions {
  /// The projected CRS, as PROJ takes it: "EPSG:32633", "EPSG:2229", a WKT or PROJJSON string.
  std::string crs;
  /// The path frame's origin (north = east = TVD = 0) on the grid: easting and northing in the
  /// CRS's own unit, elevation (m). Or, where it is not given:
  std::optional<Eigen::Vector3d> entry_grid;
  /// the origin's WGS84 latitude, longitude (deg) and elevation (m).
  std::optional<Eigen::Vector3d> entry_geographic;
  /// The convergence to use instead of the projection's (rad, grid azimuth = true − γ): a
  /// reference's, where its stations' grid azimuths were turned to true with it.
  std::optional<double> convergence_rad;
  /// Reduce ground distances to the grid by the elevation factor as well as the point scale.
  bool elevation_factor = true;
  /// The band's level: the 2-D region of each station's horizontal covariance (0.95).
  double band_probability = 0.95;
  /// Throws ArgumentError for no CRS, no entry or both, an entry not finite, a latitude beyond
  /// ±90°, a probability outside (0, 1).
  void validate() const;
};

/// One station on the grid.
struct ProjectedStation {
  double md_m = 0.0;
  Eigen::Vector3d local_N = Eigen::Vector3d::Zero();  ///< north, east, TVD in the path frame (m)
  double easting = 0.0, northing = 0.0;               ///< the CRS's unit
  double elevation_m = 0.0;
  double latitude_deg = 0.0, longitude_deg = 0.0;     ///< WGS84
  /// The band across the bore: the half-width of the station's horizontal region (m, ground) and
  /// its edges, left and right looking along the bore, on the grid (the CRS's unit) and in WGS84.
  double band_half_width_m = 0.0;
  Eigen::Vector2d left_grid = Eigen::Vector2d::Zero(), right_grid = Eigen::Vector2d::Zero();
  Eigen::Vector2d left_lonlat = Eigen::Vector2d::Zero(), right_lonlat = Eigen::Vector2d::Zero();
};

struct ProjectedPath {
  std::string crs;        ///< as given
  std::string crs_name;   ///< PROJ's name of it
  std::optional<int> epsg;  ///< its EPSG code where it has one
  std::string unit;       ///< the grid's unit as columns name it: "m", "ft", "us_ft"
  double unit_to_m = 1.0;
  double entry_easting = 0.0, entry_northing = 0.0, entry_elevation_m = 0.0;  ///< the CRS's unit; m
  double entry_latitude_deg = 0.0, entry_longitude_deg = 0.0;                ///< WGS84
  double convergence_rad = 0.0;        ///< applied
  double projection_convergence_rad = 0.0;  ///< the projection's at the entry
  double point_scale = 1.0, elevation_factor = 1.0;  ///< combined scale = their product
  double band_probability = 0.95;
  std::vector<ProjectedStation> stations;
};

/// `path` placed on the grid. Throws ArgumentError for a CRS PROJ does not know, one that is not
/// projected, or a unit other than metre, foot or US survey foot (named), and for an entry PROJ
/// cannot transform.
ProjectedPath place_path(const WrittenPath& path, const ProjectionOptions& options);

}  // namespace hddcal
