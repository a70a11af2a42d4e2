// The as-built a crew hands over (docs/as-built.md): a path placed on a project's grid
// (projected_path.hpp) written for a surveyor's CAD or a GIS. Each format through what reads it:
//  - CSV: per station md_m, the path frame's north_m, east_m, tvd_m, the grid's easting and
//    northing (named in the CRS's unit: easting_m, easting_ft, easting_us_ft), elevation_m, WGS84
//    latitude_deg, longitude_deg, the band's half-width and its edges on the grid;
//  - GeoJSON (RFC 7946: WGS84 longitude, latitude, elevation in m): the path a LineString, the
//    band a Polygon, the stations Points, the placement's CRS, convergence and scale as
//    properties (nlohmann-json);
//  - KML 2.2 (WGS84, altitudes absolute in m): the path a LineString, the band a Polygon (pugixml);
//  - DXF R12 on the grid (the CRS's unit, elevations too): the path a 3-D POLYLINE on layer PATH,
//    the band a closed POLYLINE on BAND_95, each station a POINT on STATIONS (dxflib);
//  - LandXML 1.2 on the grid (the CRS's unit, its EPSG code): the stations CgPoints
//    ("northing easting elevation"), the path and the band PlanFeatures of Lines (pugixml).
#pragma once

#include <filesystem>
#include <string>

#include "hddcal/navigation/borepath/projected_path.hpp"

namespace hddcal {

enum class AsBuiltFormat { Csv, GeoJson, Kml, Dxf, LandXml };

/// "csv", "geojson", "kml", "dxf", "landxml"; ArgumentError naming them for another.
AsBuiltFormat as_built_format(const std::string& name);
/// The usual file extension (".csv", ".geojson", ".kml", ".dxf", ".xml").
const char* as_built_extension(AsBuiltFormat format);

/// The as-built in `format`, as text. `title` names the bore in the file (its name, a job's).
std::string as_built_text(const ProjectedPath& path, AsBuiltFormat format, const std::string& title);

}  // namespace hddcal
