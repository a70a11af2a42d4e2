// ISCWSA's separation factor (navigation/borepath/separation.hpp) in geometries whose closest
// points and distances are known in closed form.
#include <gtest/gtest.h>

#include <cmath>

#include "hddcal/core/rotation.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/navigation/borepath/separation.hpp"

namespace hddcal {
namespace {

std::string fmt_md(double md) { return std::to_string(md); }

std::vector<BoreStation> straight(double inc_deg, double az_deg, double length, double step) {
  std::vector<BoreStation> s;
  for (double md = step; md <= length + 1e-9; md += step) s.push_back({md, deg2rad(inc_deg), deg2rad(az_deg), fmt_md(md)});
  return s;
}

BorePath path_of(const std::vector<BoreStation>& st, const TieOn& tie) {
  BorePathOptions o;
  const ErrorModel model = builtin_rev5_model();
  o.uncertainty = options_for(model);
  o.tie_on = tie;
  return compute_bore_path(st, model, SiteReference{}, o);
}

TEST(Separation, ParallelVerticalWellsAreTheirOffsetApartAtEveryDepth) {
  const auto st = straight(0, 0, 900, 30);
  TieOn a, b;
  b.position_N = Eigen::Vector3d(0.0, 10.0, 0.0);  // 10 m east
  const BorePath pa = path_of(st, a), pb = path_of(st, b);
  SeparationOptions o;
  o.radius_reference_m = 0.4572, o.radius_offset_m = 0.3048;
  const auto rows = separation(well_arcs(st, pa, a), well_arcs(st, pb, b), o);
  ASSERT_EQ(rows.size(), st.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    EXPECT_NEAR(rows[k].offset_md_m, st[k].md_m, 1e-4);  // the closest point at the same depth
    EXPECT_NEAR(rows[k].distance_m, 10.0, 1e-6);
    // σ_S along east, the rule with its defaults (k 3.5, S_m 0.3 m, σ_pa 0.5 m).
    const double s = std::sqrt(pa.survey.covariance_N[k](1, 1) + pb.survey.covariance_N[k](1, 1));
    EXPECT_NEAR(rows[k].sigma_s_m, s, 1e-9);
    EXPECT_NEAR(rows[k].separation_factor, (10.0 - 0.4572 - 0.3048 - 0.3) / (3.5 * std::hypot(s, 0.5)), 1e-9);
  }
  // Deeper, the positions grow less certain: the factor falls.
  EXPECT_LT(rows.back().separation_factor, rows.front().separation_factor);
}

TEST(Separation, AHorizontalBorePassingAVerticalWellIsClosestAtItsDepth) {
  // The offset vertical from (0, 5, 0) to 900 m; the reference level at TVD 500 heading north
  // from 300 m south of it: closest at the offset's md 500, 5 m apart where they cross.
  TieOn off, ref;
  off.position_N = Eigen::Vector3d(0.0, 5.0, 0.0);
  ref.station = {0.0, deg2rad(90.0), 0.0, "0"};
  ref.position_N = Eigen::Vector3d(-300.0, 0.0, 500.0);
  const auto os = straight(0, 0, 900, 30), rs = straight(90, 0, 600, 30);
  auto all = separation(well_arcs(rs, path_of(rs, ref), ref), well_arcs(os, path_of(os, off), off), SeparationOptions{});
  std::vector<SeparationRow> rows;  // the stations' rows (the closest approach falls on a station here)
  for (const auto& x : all)
    if (x.kind == SeparationRow::Kind::Station) rows.push_back(x);
  ASSERT_EQ(rows.size(), rs.size());
  const std::size_t at = 9;  // md 300: north 0
  ASSERT_NEAR(rs[at].md_m, 300.0, 1e-9);
  EXPECT_NEAR(rows[at].offset_md_m, 500.0, 1e-3);
  EXPECT_NEAR(rows[at].distance_m, 5.0, 1e-6);
  for (std::size_t k = 0; k < rows.size(); ++k) EXPECT_GE(rows[k].distance_m, 5.0 - 1e-6);
  EXPECT_NEAR(rows[0].distance_m, std::hypot(270.0, 5.0), 1e-3);
}

}  // namespace
}  // namespace hddcal
