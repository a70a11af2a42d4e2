#include "hddcal/output/as_built_export.hpp"

#include <dxflib/dl_dxf.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <pugixml.hpp>
#include <sstream>
#include <vector>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"

namespace hddcal {

namespace {

std::string csv_of(const ProjectedPath& p) {
  const std::string& u = p.unit;
  std::string out = fmt::format(
      "md_m,north_m,east_m,tvd_m,easting_{0},northing_{0},elevation_m,latitude_deg,longitude_deg,band_half_width_m,"
      "left_easting_{0},left_northing_{0},right_easting_{0},right_northing_{0}\n",
      u);
  for (const ProjectedStation& s : p.stations)
    out += fmt::format("{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.10f},{:.10f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f}\n",
                       s.md_m, s.local_N.x(), s.local_N.y(), s.local_N.z(), s.easting, s.northing, s.elevation_m,
                       s.latitude_deg, s.longitude_deg, s.band_half_width_m, s.left_grid.x(), s.left_grid.y(),
                       s.right_grid.x(), s.right_grid.y());
  return out;
}

/// The placement as it is said in every format's metadata.
nlohmann::json placement_json(const ProjectedPath& p, const std::string& title) {
  nlohmann::json j;
  j["name"] = title;
  j["crs"] = p.crs;
  j["crs_name"] = p.crs_name;
  if (p.epsg) j["epsg"] = *p.epsg;
  j["grid_unit"] = p.unit;
  j["entry"] = {{"easting", p.entry_easting}, {"northing", p.entry_northing}, {"elevation_m", p.entry_elevation_m},
                {"latitude_deg", p.entry_latitude_deg}, {"longitude_deg", p.entry_longitude_deg}};
  j["convergence_deg"] = rad2deg(p.convergence_rad);
  j["projection_convergence_deg"] = rad2deg(p.projection_convergence_rad);
  j["point_scale"] = p.point_scale;
  j["elevation_factor"] = p.elevation_factor;
  j["band_probability"] = p.band_probability;
  return j;
}

/// The band's ring: the right edges along the bore, the left ones back, closed.
template <class F>
std::vector<Eigen::Vector2d> band_ring(const ProjectedPath& p, F edge) {
  std::vector<Eigen::Vector2d> ring;
  for (const ProjectedStation& s : p.stations) ring.push_back(edge(s, true));
  for (auto it = p.stations.rbegin(); it != p.stations.rend(); ++it) ring.push_back(edge(*it, false));
  ring.push_back(ring.front());
  return ring;
}

double rounded(double x, double step) { return std::round(x / step) * step; }

std::string geojson_of(const ProjectedPath& p, const std::string& title) {
  nlohmann::json line = nlohmann::json::array(), ring = nlohmann::json::array(), features = nlohmann::json::array();
  for (const ProjectedStation& s : p.stations)
    line.push_back({rounded(s.longitude_deg, 1e-10), rounded(s.latitude_deg, 1e-10), rounded(s.elevation_m, 1e-4)});
  for (const Eigen::Vector2d& v : band_ring(p, [](const ProjectedStation& s, bool right) { return right ? s.right_lonlat : s.left_lonlat; }))
    ring.push_back({rounded(v.x(), 1e-10), rounded(v.y(), 1e-10)});
  nlohmann::json props = placement_json(p, title);
  props["kind"] = "path";
  features.push_back({{"type", "Feature"}, {"properties", props}, {"geometry", {{"type", "LineString"}, {"coordinates", line}}}});
  features.push_back({{"type", "Feature"},
                      {"properties", {{"name", title}, {"kind", "band"}, {"band_probability", p.band_probability}}},
                      {"geometry", {{"type", "Polygon"}, {"coordinates", nlohmann::json::array({ring})}}}});
  for (const ProjectedStation& s : p.stations)
    features.push_back({{"type", "Feature"},
                        {"properties",
                         {{"kind", "station"}, {"md_m", rounded(s.md_m, 1e-4)}, {"easting", rounded(s.easting, 1e-4)},
                          {"northing", rounded(s.northing, 1e-4)}, {"elevation_m", rounded(s.elevation_m, 1e-4)},
                          {"band_half_width_m", rounded(s.band_half_width_m, 1e-4)}}},
                        {"geometry",
                         {{"type", "Point"},
                          {"coordinates", {rounded(s.longitude_deg, 1e-10), rounded(s.latitude_deg, 1e-10), rounded(s.elevation_m, 1e-4)}}}}});
  return nlohmann::json({{"type", "FeatureCollection"}, {"name", title}, {"features", features}}).dump(1) + "\n";
}

std::string xml_text(const pugi::xml_document& doc) {
  std::ostringstream out;
  doc.save(out, "  ", pugi::format_default, pugi::encoding_utf8);
  return out.str();
}

/// The document's root element `name` in namespace `ns`, after an XML 1.0 UTF-8 declaration.
pugi::xml_node xml_root(pugi::xml_document& doc, const char* name, const char* ns) {
  auto decl = doc.append_child(pugi::node_declaration);
  decl.append_attribute("version") = "1.0";
  decl.append_attribute("encoding") = "UTF-8";
  pugi::xml_node root = doc.append_child(name);
  root.append_attribute("xmlns") = ns;
  return root;
}

std::string kml_of(const ProjectedPath& p, const std::string& title) {
  pugi::xml_document doc;
  pugi::xml_node d = xml_root(doc, "kml", "http://www.opengis.net/kml/2.2");
  d = d.append_child("Document");
  d.append_child("name").text() = title.c_str();
  d.append_child("description").text() =
      fmt::format("hddcal as-built on {} ({}): convergence {:.6f} deg, point scale {:.9f}, elevation factor {:.9f}",
                  p.crs, p.crs_name, rad2deg(p.convergence_rad), p.point_scale, p.elevation_factor)
          .c_str();
  std::string coords;
  for (const ProjectedStation& s : p.stations)
    coords += fmt::format("{:.10f},{:.10f},{:.4f} ", s.longitude_deg, s.latitude_deg, s.elevation_m);
  pugi::xml_node path = d.append_child("Placemark");
  path.append_child("name").text() = "path";
  pugi::xml_node ls = path.append_child("LineString");
  ls.append_child("altitudeMode").text() = "absolute";
  ls.append_child("coordinates").text() = coords.c_str();
  std::string ring;
  for (const Eigen::Vector2d& v : band_ring(p, [](const ProjectedStation& s, bool right) { return right ? s.right_lonlat : s.left_lonlat; }))
    ring += fmt::format("{:.10f},{:.10f},0 ", v.x(), v.y());
  pugi::xml_node band = d.append_child("Placemark");
  band.append_child("name").text() = fmt::format("band {:g} %", 100 * p.band_probability).c_str();
  pugi::xml_node poly = band.append_child("Polygon");
  poly.append_child("altitudeMode").text() = "clampToGround";
  poly.append_child("outerBoundaryIs").append_child("LinearRing").append_child("coordinates").text() = ring.c_str();
  return xml_text(doc);
}

/// "northing easting elevation", LandXML's order, in the grid's unit.
std::string nez(double n, double e, double z) { return fmt::format("{:.4f} {:.4f} {:.4f}", n, e, z); }

void landxml_lines(pugi::xml_node features, const char* name, const std::vector<Eigen::Vector3d>& ne_z) {
  pugi::xml_node f = features.append_child("PlanFeature");
  f.append_attribute("name") = name;
  pugi::xml_node g = f.append_child("CoordGeom");
  for (std::size_t k = 0; k + 1 < ne_z.size(); ++k) {
    pugi::xml_node l = g.append_child("Line");
    l.append_child("Start").text() = nez(ne_z[k].x(), ne_z[k].y(), ne_z[k].z()).c_str();
    l.append_child("End").text() = nez(ne_z[k + 1].x(), ne_z[k + 1].y(), ne_z[k + 1].z()).c_str();
  }
}

std::string landxml_of(const ProjectedPath& p, const std::string& title) {
  pugi::xml_document doc;
  pugi::xml_node x = xml_root(doc, "LandXML", "http://www.landxml.org/schema/LandXML-1.2");
  x.append_attribute("version") = "1.2";
  pugi::xml_node units = x.append_child("Units");
  pugi::xml_node u = units.append_child(p.unit == "m" ? "Metric" : "Imperial");
  u.append_attribute("linearUnit") = p.unit == "m" ? "meter" : p.unit == "ft" ? "foot" : "USSurveyFoot";
  u.append_attribute("areaUnit") = p.unit == "m" ? "squareMeter" : "squareFoot";
  u.append_attribute("volumeUnit") = p.unit == "m" ? "cubicMeter" : "cubicFeet";
  u.append_attribute("angularUnit") = "decimal degrees";
  pugi::xml_node cs = x.append_child("CoordinateSystem");
  cs.append_attribute("name") = p.crs_name.c_str();
  if (p.epsg) cs.append_attribute("epsgCode") = std::to_string(*p.epsg).c_str();
  cs.append_attribute("desc") = fmt::format("convergence {:.6f} deg, point scale {:.9f}, elevation factor {:.9f}",
                                            rad2deg(p.convergence_rad), p.point_scale, p.elevation_factor)
                                    .c_str();
  pugi::xml_node app = x.append_child("Application");
  app.append_attribute("name") = "hddcal";
  pugi::xml_node pts = x.append_child("CgPoints");
  pts.append_attribute("name") = title.c_str();
  const double z_unit = 1.0 / p.unit_to_m;
  std::vector<Eigen::Vector3d> line, ring;
  for (const ProjectedStation& s : p.stations) {
    pugi::xml_node c = pts.append_child("CgPoint");
    c.append_attribute("name") = fmt::format("md {:.3f} m", s.md_m).c_str();
    c.append_attribute("code") = "station";
    c.text() = nez(s.northing, s.easting, s.elevation_m * z_unit).c_str();
    line.emplace_back(s.northing, s.easting, s.elevation_m * z_unit);
  }
  for (const Eigen::Vector2d& v : band_ring(p, [](const ProjectedStation& s, bool right) { return right ? s.right_grid : s.left_grid; }))
    ring.emplace_back(v.y(), v.x(), 0.0);
  pugi::xml_node features = x.append_child("PlanFeatures");
  landxml_lines(features, "path", line);
  landxml_lines(features, fmt::format("band {:g} %", 100 * p.band_probability).c_str(), ring);
  return xml_text(doc);
}

/// dxflib writes to a file: a scratch file of this process, read back and removed.
std::string dxf_of(const ProjectedPath& p) {
  std::string name = (std::filesystem::temp_directory_path() / "hddcal-dxf-XXXXXX").string();
  const int fd = mkstemp(name.data());
  if (fd < 0) throw Error(fmt::format("{}: cannot create a scratch file for the DXF", name));
  close(fd);
  struct Remove {
    std::string n;
    ~Remove() { std::remove(n.c_str()); }
  } remove{name};
  {
    DL_Dxf dxf;
    std::unique_ptr<DL_WriterA> dw(dxf.out(name.c_str(), DL_Codes::AC1009));
    if (!dw) throw Error(fmt::format("{}: dxflib cannot write the scratch file", name));
    dxf.writeHeader(*dw);
    dw->sectionEnd();
    dw->sectionEntities();
    const double z_unit = 1.0 / p.unit_to_m;
    const DL_Attributes path("PATH", 1, 0, "CONTINUOUS", 1.0), band("BAND_95", 3, 0, "CONTINUOUS", 1.0),
        station("STATIONS", 7, 0, "CONTINUOUS", 1.0);
    dxf.writePolyline(*dw, DL_PolylineData(static_cast<int>(p.stations.size()), 0, 0, 8), path);  // 8: a 3-D polyline
    for (const ProjectedStation& s : p.stations) dxf.writeVertex(*dw, DL_VertexData(s.easting, s.northing, s.elevation_m * z_unit));
    dxf.writePolylineEnd(*dw);
    const auto ring = band_ring(p, [](const ProjectedStation& s, bool right) { return right ? s.right_grid : s.left_grid; });
    dxf.writePolyline(*dw, DL_PolylineData(static_cast<int>(ring.size() - 1), 0, 0, 1), band);  // 1: closed
    for (std::size_t k = 0; k + 1 < ring.size(); ++k) dxf.writeVertex(*dw, DL_VertexData(ring[k].x(), ring[k].y(), 0.0));
    dxf.writePolylineEnd(*dw);
    for (const ProjectedStation& s : p.stations)
      dxf.writePoint(*dw, DL_PointData(s.easting, s.northing, s.elevation_m * z_unit), station);
    dw->sectionEnd();
    dw->dxfEOF();
    dw->close();
  }
  std::ifstream in(name, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

AsBuiltFormat as_built_format(const std::string& name) {
  if (name == "csv") return AsBuiltFormat::Csv;
  if (name == "geojson") return AsBuiltFormat::GeoJson;
  if (name == "kml") return AsBuiltFormat::Kml;
  if (name == "dxf") return AsBuiltFormat::Dxf;
  if (name == "landxml") return AsBuiltFormat::LandXml;
  throw ArgumentError(fmt::format("the as-built's format '{}': one of csv, geojson, kml, dxf, landxml", name));
}

const char* as_built_extension(AsBuiltFormat f) {
  switch (f) {
    case AsBuiltFormat::Csv: return ".csv";
    case AsBuiltFormat::GeoJson: return ".geojson";
    case AsBuiltFormat::Kml: return ".kml";
    case AsBuiltFormat::Dxf: return ".dxf";
    case AsBuiltFormat::LandXml: return ".xml";
  }
  return "";
}

std::string as_built_text(const ProjectedPath& p, AsBuiltFormat f, const std::string& title) {
  switch (f) {
    case AsBuiltFormat::Csv: return csv_of(p);
    case AsBuiltFormat::GeoJson: return geojson_of(p, title);
    case AsBuiltFormat::Kml: return kml_of(p, title);
    case AsBuiltFormat::Dxf: return dxf_of(p);
    case AsBuiltFormat::LandXml: return landxml_of(p, title);
  }
  return {};
}

}  // namespace hddcal
