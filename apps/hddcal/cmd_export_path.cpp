// hddcal export-path PATH.csv --crs EPSG:CODE (--entry EASTING,NORTHING,ELEVATION | --entry-latlon LAT,LON,ELEVATION)
//                    [--format csv|geojson|kml|dxf|landxml] [--convergence DEG] [--no-elevation-factor]
//                    [--md-unit m|ft] [--name NAME] -o OUT
#include <fmt/format.h>

#include "commands.hpp"
#include "format.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/path_csv.hpp"
#include "hddcal/navigation/borepath/projected_path.hpp"
#include "hddcal/output/as_built_export.hpp"

namespace hddcal::cli {

Action add_export_path(CLI::App& app) {
  struct Args {
    std::string input, output, crs, format = "csv", md_unit = "m", name;
    std::vector<double> entry, entry_latlon;
    std::optional<double> convergence_deg;
    bool no_elevation_factor = false;
  };
  auto a = std::make_shared<Args>();
  app.add_option("path", a->input, "a path hddcal wrote (PATH.csv of path, job or intersect)")->required();
  app.add_option("--crs", a->crs, "the project's projected CRS, as PROJ names it (EPSG:CODE)")->required();
  app.add_option("--entry", a->entry, "the path frame's origin on the grid: easting, northing (the CRS's unit), elevation (m)")
      ->delimiter(',')
      ->expected(3);
  app.add_option("--entry-latlon", a->entry_latlon, "or in WGS84: latitude, longitude (deg), elevation (m)")
      ->delimiter(',')
      ->expected(3);
  app.add_option("--format", a->format, "csv, geojson, kml, dxf or landxml")
      ->check(CLI::IsMember({"csv", "geojson", "kml", "dxf", "landxml"}))
      ->capture_default_str();
  app.add_option("--convergence", a->convergence_deg,
                 "the grid convergence to use (deg, grid azimuth = true − γ; default: the projection's at the entry)");
  app.add_flag("--no-elevation-factor", a->no_elevation_factor, "reduce ground distances by the point scale only");
  app.add_option("--md-unit", a->md_unit, "the path's md unit")->check(CLI::IsMember({"m", "ft"}))->capture_default_str();
  app.add_option("--name", a->name, "the bore's name in the file (default: the path file's stem)");
  app.add_option("-o,--output", a->output, "file to write")->required();
  return [a]() {
    if (a->entry.empty() == a->entry_latlon.empty()) throw ArgumentError("--entry or --entry-latlon: one of them");
    check_outputs({a->input}, {a->output});
    set_current_input(a->input);
    const WrittenPath path = read_path_csv(a->input, a->md_unit == "ft" ? 0.3048 : 1.0);
    ProjectionOptions o;
    o.crs = a->crs;
    if (!a->entry.empty()) o.entry_grid = Eigen::Vector3d(a->entry[0], a->entry[1], a->entry[2]);
    else o.entry_geographic = Eigen::Vector3d(a->entry_latlon[0], a->entry_latlon[1], a->entry_latlon[2]);
    if (a->convergence_deg) o.convergence_rad = deg2rad(*a->convergence_deg);
    o.elevation_factor = !a->no_elevation_factor;
    const ProjectedPath p = place_path(path, o);
    const std::string title = a->name.empty() ? std::filesystem::path(a->input).stem().string() : a->name;
    write_outputs({{a->output, as_built_text(p, as_built_format(a->format), title)}});
    fmt::print("{} ({}), grid unit {}\n", p.crs, p.crs_name, p.unit);
    fmt::print("entry: easting {:.3f}, northing {:.3f}, elevation {:.3f} m; {:.8f}°, {:.8f}° (WGS84)\n", p.entry_easting,
               p.entry_northing, p.entry_elevation_m, p.entry_latitude_deg, p.entry_longitude_deg);
    fmt::print("grid convergence {:.5f}° (the projection's {:.5f}°), point scale {:.8f}, elevation factor {:.8f}, "
               "combined {:.8f}\n",
               rad2deg(p.convergence_rad), rad2deg(p.projection_convergence_rad), p.point_scale, p.elevation_factor,
               p.point_scale * p.elevation_factor);
    const ProjectedStation& end = p.stations.back();
    fmt::print("{} stations; the last at easting {:.3f}, northing {:.3f}, elevation {:.3f} m -> {}\n", p.stations.size(),
               end.easting, end.northing, end.elevation_m, a->output);
    return 0;
  };
}

}  // namespace hddcal::cli
