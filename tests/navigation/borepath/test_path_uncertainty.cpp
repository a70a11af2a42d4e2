// The bore path's positions and covariances against the ISCWSA example workbooks
// (tests/data/iscwsa, copied from the ISCWSA example workbooks: ISCWSA test well #1 with the MWD Rev4
// and Rev5 models, diagnostic covariances by Copsegrove Developments), and minimum curvature
// against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/error_model_reader.hpp"
#include "hddcal/io/site_reference_json.hpp"
#include "hddcal/io/bore_stations_csv.hpp"
#include "hddcal/navigation/borepath/bore_path.hpp"
#include "hddcal/navigation/borepath/path_locator.hpp"
#include "hddcal/navigation/borepath/path_uncertainty.hpp"

using namespace hddcal;

namespace {

const std::filesystem::path kIscwsa = std::filesystem::path(HDDCAL_TEST_DATA) / "iscwsa";

/// The six elements (nn, ee, vv, ne, nv, ev) of a covariance.
std::array<double, 6> six(const Eigen::Matrix3d& c) {
  return {c(0, 0), c(1, 1), c(2, 2), c(0, 1), c(0, 2), c(1, 2)};
}

struct Diagnostic {
  double md;
  std::string source;
  std::array<double, 6> value;
};

std::vector<Diagnostic> read_validation(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);  // header md,source,nn,ee,vv,ne,nv,ev
  std::vector<Diagnostic> out;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string field;
    Diagnostic d{};
    std::getline(ss, field, ',');
    d.md = std::stod(field);
    std::getline(ss, d.source, ',');
    for (auto& v : d.value) {
      std::getline(ss, field, ',');
      v = std::stod(field);
    }
    out.push_back(d);
  }
  return out;
}

/// Every source's six elements at every validation depth within 1 % + 0.002 m² (the validation
/// tolerance; the diagnostic tables are printed to 4 decimals), and the totals.
/// With `header`, the model's header is read too; without, the options are inferred from
/// the table alone (the command line's case when no model-info file sits beside the table).
void check_example(const std::string& name, double* worst_excess, bool header = true) {
  const auto ref = read_site_reference(kIscwsa / (name + ".reference.json"));
  auto model = read_error_model(kIscwsa / (name + ".model.csv"));
  if (header) model.info = read_error_model_info(kIscwsa / (name + ".model-info.json"));
  const auto stations = read_bore_stations(kIscwsa / (name + ".wellpath.csv"), ref);
  const PathUncertainty u = path_uncertainty(stations, model, ref, options_for(model));
  const auto diag = read_validation(kIscwsa / (name + ".validation.csv"));
  ASSERT_GT(diag.size(), 100u);
  std::size_t checked = 0;
  for (const auto& d : diag) {
    std::size_t k = 0;
    while (k < stations.size() && std::abs(stations[k].md_m - d.md * ref.depth_to_m()) > 1e-6) ++k;  // the table's depth units
    ASSERT_LT(k, stations.size()) << "validation depth " << d.md << " is not a station";
    Eigen::Matrix3d c;
    if (d.source == "TOTAL" || d.source == "Totals") {
      c = u.covariance_N[k];
    } else {
      // The workbook's quirk: the Rev5 XCLL term's sheet is named XCLA.
      const std::string code = d.source == "XCLA" ? "XCLL" : d.source;
      std::size_t i = 0;
      while (i < u.sources.size() && u.sources[i] != code) ++i;
      ASSERT_LT(i, u.sources.size()) << "no term " << code;
      c = u.source_covariance[i][k];
    }
    const auto got = six(c);
    for (int j = 0; j < 6; ++j) {
      const double tol = 0.01 * std::abs(d.value[j]) + 0.002;
      EXPECT_NEAR(got[j], d.value[j], tol) << name << " md " << d.md << " " << d.source << " element " << j;
      *worst_excess = std::max(*worst_excess, std::abs(got[j] - d.value[j]) / tol);
      ++checked;
    }
  }
  EXPECT_EQ(checked, diag.size() * 6);
}

}  // namespace

TEST(PathUncertainty, IscwsaRev4Example1MatchesDiagnostics) {
  double worst = 0;
  check_example("mwd-rev4.example-1", &worst);
  check_example("mwd-rev4.example-1", &worst, false);
  std::printf("rev4: worst deviation %.3f of the tolerance\n", worst);
}

TEST(PathUncertainty, IscwsaRev5Example1MatchesDiagnostics) {
  double worst = 0;
  check_example("mwd-rev5.example-1", &worst);
  check_example("mwd-rev5.example-1", &worst, false);
  std::printf("rev5: worst deviation %.3f of the tolerance\n", worst);
}

TEST(BorePath, MinimumCurvatureOfACircularArcIsExact) {
  // A build at constant rate from vertical in the plane of azimuth 30°: radius R, the path
  // after arc length s has horizontal offset R(1 − cos(s/R)) and depth R sin(s/R).
  const double R = 573.0, az = deg2rad(30.0);
  std::vector<BoreStation> s;
  for (int k = 0; k <= 30; ++k) {
    const double md = 10.0 * k + 0.37 * k * k;  // uneven courses
    s.push_back({md, md / R, az, ""});
  }
  const auto p = minimum_curvature(s);
  for (std::size_t k = 0; k < s.size(); ++k) {
    const double a = s[k].md_m / R;
    const double h = R * (1 - std::cos(a));
    EXPECT_NEAR(p[k].x(), h * std::cos(az), 1e-9);
    EXPECT_NEAR(p[k].y(), h * std::sin(az), 1e-9);
    EXPECT_NEAR(p[k].z(), R * std::sin(a), 1e-9);
    // A point within a course lies on the same circle.
    if (k > 0) {
      const double md = s[k].md_m - 3.1;
      const PathPoint q = point_at_md(s, p, md);
      EXPECT_NEAR(q.position_N.z(), R * std::sin(md / R), 1e-9);
      EXPECT_NEAR(q.tangent_N.z(), std::cos(md / R), 1e-12);
    }
  }
}

TEST(BorePath, StraightHoldAndHorizontalTurn) {
  // A hold at 63° inclination, azimuth 200°: the displacement is the course times the tangent.
  std::vector<BoreStation> hold;
  for (int k = 0; k < 5; ++k) hold.push_back({100.0 + 9.6 * k, deg2rad(63.0), deg2rad(200.0), ""});
  const auto p = minimum_curvature(hold);
  const Eigen::Vector3d t = bore_tangent(deg2rad(63.0), deg2rad(200.0));
  for (int k = 0; k < 5; ++k) EXPECT_LT((p[k] - 9.6 * k * t).norm(), 1e-12);
  // A horizontal turn of 90° over a quarter circle of radius 100 m: from north to east.
  const double R = 100.0;
  std::vector<BoreStation> turn{{0.0, kPi / 2, 0.0, ""}, {kPi / 2 * R, kPi / 2, kPi / 2, ""}};
  const auto q = minimum_curvature(turn);
  EXPECT_NEAR(q[1].x(), R, 1e-9);
  EXPECT_NEAR(q[1].y(), R, 1e-9);
  EXPECT_NEAR(q[1].z(), 0.0, 1e-12);
}

TEST(BorePath, DeviationFromPlanInItsFrame) {
  // A horizontal plan heading east at 15 m depth; a station 0.4 m above and 0.3 m to the
  // right (south) of it: high +0.4, right +0.3; σ from a diagonal covariance.
  std::vector<BoreStation> plan{{0.0, kPi / 2, kPi / 2, ""}, {100.0, kPi / 2, kPi / 2, ""}};
  std::vector<Eigen::Vector3d> pp{{0, 0, 15}, {0, 100, 15}};
  const Eigen::Vector3d x(-0.3, 42.0, 15.0 - 0.4);
  const Eigen::Matrix3d cov = Eigen::Vector3d(0.04, 0.09, 0.16).asDiagonal();
  const PlanDeviation d = deviation_from_plan(plan, pp, x, cov);
  EXPECT_NEAR(d.plan_md_m, 42.0, 1e-6);
  EXPECT_NEAR(d.high_m, 0.4, 1e-9);
  EXPECT_NEAR(d.right_m, 0.3, 1e-9);
  EXPECT_NEAR(d.along_m, 0.0, 1e-6);
  EXPECT_NEAR(d.sigma_high_m, 0.4, 1e-12);   // the vertical σ
  EXPECT_NEAR(d.sigma_right_m, 0.2, 1e-12);  // the north σ: right of east is south
}

TEST(PathUncertainty, RandomAndSystematicPropagationOfAConstantBias) {
  // A straight vertical well, one depth-scale term: the systematic error at depth D is
  // ε·D along the bore (D = sum of courses); a random reference error gives ε at every depth.
  SiteReference ref;
  ErrorModel m;
  auto term = [](const char* code, double magnitude, Propagation p, const char* depth) {
    ErrorTerm t;
    t.code = t.weighting = code;
    t.magnitude = t.magnitude_as_given = magnitude;
    t.propagation = p;
    t.depth = depth;
    return t;
  };
  m.terms.push_back(term("DSF", 0.001, Propagation::Systematic, "MD"));
  m.terms.push_back(term("DREF", 0.35, Propagation::Random, "1"));
  std::vector<BoreStation> s;
  for (int k = 0; k <= 20; ++k) s.push_back({30.0 * k, 0.0, 0.0, ""});
  const auto u = path_uncertainty(s, m, ref, {});
  for (std::size_t k = 0; k < s.size(); ++k) {
    EXPECT_NEAR(u.source_covariance[0][k](2, 2), std::pow(0.001 * s[k].md_m, 2), 1e-12);
    EXPECT_NEAR(u.source_covariance[1][k](2, 2), k == 0 ? 0.0 : 0.35 * 0.35, 1e-12);
    EXPECT_NEAR(u.covariance_N[k](0, 0), 0.0, 1e-15);
  }
}

TEST(PathUncertainty, BadFormulaIsRefusedAtItsCell) {
  const std::string table =
      "Code,Magnitude,Units,Prop.,Depth Formula,Inclination Formula,Azimuth Formula\n"
      "ABC,1,deg,S,0,Sin(Inc,0\n";
  try {
    parse_error_model(table, "m.csv");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2u);
    EXPECT_EQ(e.column(), 15u);  // the inclination formula's cell
  }
  EXPECT_THROW(parse_error_model("Code,Magnitude,Units,Prop.,Depth Formula,Inclination Formula,Azimuth Formula\n"
                                 "ABC,1,furlong,S,0,0,0\n",
                                 "m.csv"),
               InputError);
  EXPECT_THROW(parse_error_model("Code,Magnitude,Units,Prop.,Depth Formula,Inclination Formula,Azimuth Formula\n"
                                 "ABC,1,deg,S,0,Sin(Wobble),0\n",
                                 "m.csv"),
               InputError);
}

// ISCWSA test well #2 (feet; a vertical top hole, then courses of 2.16 ft and 1.5 ft after
// full-length ones): every source within the tolerance, the close stations' XYM3E/XYM4E included
// (the Rev5 workbook's close-station coefficient, docs/model.md).
TEST(PathUncertainty, IscwsaRev5Example2WithCloseStationsMatchesDiagnostics) {
  double worst = 0;
  check_example("mwd-rev5.example-2", &worst);
  std::printf("rev5 example 2: worst deviation %.3f of the tolerance\n", worst);
}
