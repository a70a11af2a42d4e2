// The as-built's DXF and LandXML reopened by the libraries made for them (dxflib's reader,
// pugixml's parser) give back the stations placed on the grid (0.1 mm, the files' digits);
// the band around them holds every station's 95 % lateral half-width; and the placement's
// point scale and convergence are PROJ's own proj_factors at the entry (1e-9, 1e-7°).
#include "hddcal/output/as_built_export.hpp"

#include <dxflib/dl_creationadapter.h>
#include <dxflib/dl_dxf.h>
#include <gtest/gtest.h>
#include <proj.h>

#include <cmath>
#include <pugixml.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/navigation/borepath/projected_path.hpp"

using namespace hddcal;

namespace {

/// A 500 m bore at 120° true, dropping 8 m, its σ growing along it.
WrittenPath bore() {
  WrittenPath p;
  for (int k = 0; k <= 50; ++k) {
    const double s = 10.0 * k, az = deg2rad(120.0);
    p.stations.push_back({s, deg2rad(89.0), az, ""});
    p.position_N.emplace_back(s * std::cos(az), s * std::sin(az), 8.0 * k / 50.0);
    p.covariance_N.push_back(Eigen::Vector3d(0.01, 0.02, 0.01).asDiagonal() * (1.0 + k));
  }
  return p;
}

ProjectedPath placed(const std::string& crs) {
  ProjectionOptions o;
  o.crs = crs;
  o.entry_geographic = Eigen::Vector3d(47.3, 8.9, 410.0);
  return place_path(bore(), o);
}

struct Collect : DL_CreationAdapter {
  std::vector<std::string> polyline_layers;
  std::vector<std::vector<DL_VertexData>> vertices;
  std::vector<DL_PointData> points;
  void addPolyline(const DL_PolylineData&) override {
    polyline_layers.push_back(getAttributes().getLayer());
    vertices.emplace_back();
  }
  void addVertex(const DL_VertexData& v) override { vertices.back().push_back(v); }
  void addPoint(const DL_PointData& p) override { points.push_back(p); }
};

}  // namespace

TEST(AsBuiltExport, DxfReopenedByDxflibGivesTheStations) {
  const ProjectedPath p = placed("EPSG:32632");
  std::istringstream in(as_built_text(p, AsBuiltFormat::Dxf, "bore"));
  DL_Dxf dxf;
  Collect c;
  ASSERT_TRUE(dxf.in(in, &c));
  ASSERT_EQ(c.polyline_layers, (std::vector<std::string>{"PATH", "BAND_95"}));
  ASSERT_EQ(c.vertices[0].size(), p.stations.size());
  ASSERT_EQ(c.points.size(), p.stations.size());
  for (std::size_t k = 0; k < p.stations.size(); ++k) {
    const ProjectedStation& s = p.stations[k];
    EXPECT_NEAR(c.vertices[0][k].x, s.easting, 1e-4);
    EXPECT_NEAR(c.vertices[0][k].y, s.northing, 1e-4);
    EXPECT_NEAR(c.vertices[0][k].z, s.elevation_m, 1e-4);
    EXPECT_NEAR(c.points[k].x, s.easting, 1e-4);
  }
  // The band: each station's edges its 95 % half-width (√(5.991 σ²_lateral)) either side, on the grid.
  ASSERT_EQ(c.vertices[1].size(), 2 * p.stations.size());
  for (std::size_t k = 0; k < p.stations.size(); ++k) {
    const ProjectedStation& s = p.stations[k];
    const double az = deg2rad(120.0), n = bore().covariance_N[k](0, 0), e = bore().covariance_N[k](1, 1);
    const double lateral = std::sin(az) * std::sin(az) * n + std::cos(az) * std::cos(az) * e;
    EXPECT_NEAR(s.band_half_width_m, std::sqrt(5.991464547 * lateral), 1e-6);
    const double dx = c.vertices[1][k].x - s.easting, dy = c.vertices[1][k].y - s.northing;
    EXPECT_NEAR(std::hypot(dx, dy), s.band_half_width_m * p.point_scale * p.elevation_factor, 2e-4);
  }
}

TEST(AsBuiltExport, LandXmlReopenedByPugixmlGivesTheStations) {
  const ProjectedPath p = placed("EPSG:2056");
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(as_built_text(p, AsBuiltFormat::LandXml, "bore").c_str()));
  const pugi::xml_node x = doc.child("LandXML");
  EXPECT_STREQ(x.child("CoordinateSystem").attribute("epsgCode").value(), "2056");
  EXPECT_STREQ(x.child("Units").child("Metric").attribute("linearUnit").value(), "meter");
  std::size_t k = 0;
  for (const pugi::xml_node c : x.child("CgPoints").children("CgPoint")) {
    ASSERT_LT(k, p.stations.size());
    std::istringstream t(c.text().get());
    double n = 0, e = 0, z = 0;
    t >> n >> e >> z;
    EXPECT_NEAR(n, p.stations[k].northing, 1e-4);
    EXPECT_NEAR(e, p.stations[k].easting, 1e-4);
    EXPECT_NEAR(z, p.stations[k].elevation_m, 1e-4);
    ++k;
  }
  EXPECT_EQ(k, p.stations.size());
  std::size_t lines = 0;
  for (const pugi::xml_node l : x.child("PlanFeatures").first_child().child("CoordGeom").children("Line")) lines += l ? 1 : 0;
  EXPECT_EQ(lines, p.stations.size() - 1);
}

TEST(AsBuiltExport, ScaleAndConvergenceArePROJsOwnFactors) {
  // proj_factors on the projection alone at the entry's own geographic coordinates.
  const ProjectedPath p = placed("EPSG:32632");
  PJ_CONTEXT* ctx = proj_context_create();
  PJ* utm = proj_create(ctx, "+proj=utm +zone=32 +ellps=WGS84");
  ASSERT_NE(utm, nullptr);
  const PJ_FACTORS f = proj_factors(utm, proj_coord(deg2rad(p.entry_longitude_deg), deg2rad(p.entry_latitude_deg), 0, 0));
  EXPECT_NEAR(p.point_scale, f.parallel_scale, 1e-9);
  EXPECT_NEAR(rad2deg(p.convergence_rad), rad2deg(f.meridian_convergence), 1e-7);
  proj_destroy(utm);
  proj_context_destroy(ctx);
}

TEST(AsBuiltExport, RefusesWhatCannotBePlaced) {
  ProjectionOptions o;
  o.crs = "EPSG:32632";
  EXPECT_THROW(place_path(bore(), o), ArgumentError);  // no entry
  o.entry_geographic = Eigen::Vector3d(95.0, 8.0, 0.0);
  EXPECT_THROW(place_path(bore(), o), ArgumentError);  // latitude beyond 90°
  o.entry_geographic = Eigen::Vector3d(47.0, 8.0, 0.0);
  o.crs = "EPSG:4326";
  EXPECT_THROW(place_path(bore(), o), ArgumentError);  // not projected
  EXPECT_THROW(as_built_format("shp"), ArgumentError);
}
