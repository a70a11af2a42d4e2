// The OWSG "Set A" tool models shipped by name, read from their sheets as published, against
// the ISCWSA Rev5 example workbooks' diagnostic covariances (tests/data/iscwsa): a Set A term
// that is the Rev5 term of the same code (the same weighting, scaled by the magnitudes' ratio)
// must give the workbook's covariance scaled by the square of that ratio. XYM3E and XYM4E carry
// the close-station factor Max(1, sqrt(10/(MD-MDPrev))) in their formulas in Set A and not in
// the Rev5 example's table: the same covariance either way (well #2 has courses of 1.5 ft).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include "hddcal/core/errors.hpp"
#include "hddcal/io/bore_stations_csv.hpp"
#include "hddcal/io/error_model_reader.hpp"
#include "hddcal/io/site_reference_json.hpp"
#include "hddcal/navigation/borepath/path_uncertainty.hpp"

using namespace hddcal;

namespace {

const std::filesystem::path kIscwsaDir = std::filesystem::path(HDDCAL_TEST_DATA) / "iscwsa";

struct Row {
  double md;
  std::string source;
  std::array<double, 6> value;
};

std::vector<Row> diagnostics(const std::string& name) {
  std::ifstream in(kIscwsaDir / (name + ".validation.csv"));
  std::string line;
  std::getline(in, line);
  std::vector<Row> out;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string f;
    Row r{};
    std::getline(ss, f, ',');
    r.md = std::stod(f);
    std::getline(ss, r.source, ',');
    for (auto& v : r.value) std::getline(ss, f, ','), v = std::stod(f);
    out.push_back(r);
  }
  return out;
}

const ErrorTerm* term(const ErrorModel& m, const std::string& code) {
  for (const auto& t : m.terms)
    if (t.code == code) return &t;
  return nullptr;
}

/// The Set A model `sheet` on ISCWSA well `well`: every term it shares with the workbook's
/// Rev5 model (same code, weighting, random or not) within 1 % + 0.002 m² of the diagnostic
/// scaled by (magnitude ratio)². Returns how many terms were compared.
std::set<std::string> compare(const std::string& sheet, const std::string& well) {
  const ErrorModel a = builtin_error_model(sheet);
  const ErrorModel rev5 = read_error_model(kIscwsaDir / (well + ".model.csv"));
  const auto ref = read_site_reference(kIscwsaDir / (well + ".reference.json"));
  const auto stations = read_bore_stations(kIscwsaDir / (well + ".wellpath.csv"), ref);
  PathUncertaintyOptions o = options_for(a);
  o.per_source = true;
  const PathUncertainty u = path_uncertainty(stations, a, ref, o);
  std::set<std::string> compared;
  for (const auto& d : diagnostics(well)) {
    // The workbook names Rev5's XCLL sheet XCLA; Set A calls the term XCLA.
    const std::string rev5_code = d.source == "XCLA" ? "XCLL" : d.source;
    const ErrorTerm* ta = term(a, d.source);
    const ErrorTerm* tr = term(rev5, rev5_code);
    if (!ta || !tr) continue;
    if ((ta->propagation == Propagation::Random) != (tr->propagation == Propagation::Random)) continue;
    if (tr->magnitude == 0) continue;
    std::size_t k = 0;
    while (k < stations.size() && std::abs(stations[k].md_m - d.md * ref.depth_to_m()) > 1e-6) ++k;
    EXPECT_LT(k, stations.size());
    std::size_t i = 0;
    while (i < u.sources.size() && u.sources[i] != d.source) ++i;
    EXPECT_LT(i, u.sources.size());
    const double scale = std::pow(ta->magnitude / tr->magnitude, 2);
    const Eigen::Matrix3d& c = u.source_covariance[i][k];
    const std::array<double, 6> got{c(0, 0), c(1, 1), c(2, 2), c(0, 1), c(0, 2), c(1, 2)};
    for (int j = 0; j < 6; ++j) {
      const double want = d.value[j] * scale;
      EXPECT_NEAR(got[j], want, 0.01 * std::abs(want) + 0.002 * scale)
          << sheet << " on " << well << " md " << d.md << " " << d.source << " element " << j;
    }
    compared.insert(d.source);
  }
  return compared;
}

}  // namespace

TEST(OwsgModels, ShippedSheetsReadAsPublished) {
  const auto models = builtin_error_models();
  ASSERT_GE(models.size(), 14u);
  EXPECT_EQ(models.front().name, "ISCWSA-MWD-Rev5");
  for (const auto& m : models) {
    if (m.prefix.empty()) continue;
    // Every Set A sheet of this release: "Revision No" 5.1 (stored 5.0999999999999996).
    ASSERT_TRUE(m.revision) << m.name;
    EXPECT_NEAR(*m.revision, 5.1, 1e-9) << m.name;
    EXPECT_GE(m.terms, 30u) << m.name;
    const ErrorModel e = builtin_error_model(m.name);
    // "XCL Tortuosity: 1 deg / 100 ft" = π/180 rad per 30.48 m.
    ASSERT_TRUE(e.info.tortuosity_rad_per_m) << m.name;
    EXPECT_NEAR(*e.info.tortuosity_rad_per_m, std::numbers::pi / 180.0 / 30.48, 1e-12) << m.name;
  }
  // By name, case-insensitive; a misspelt one refused with the nearest.
  EXPECT_EQ(builtin_error_model("mwd+ifr1").info.name, "MWD+IFR1");
  try {
    builtin_error_model("MWD+IFR");
    FAIL() << "an unknown model was accepted";
  } catch (const ArgumentError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean MWD+IFR1"), std::string::npos) << e.what();
  }
}

TEST(OwsgModels, SetATermsMatchTheRev5WorkbookWhereTheyAreItsTerms) {
  for (const std::string well : {"mwd-rev5.example-1", "mwd-rev5.example-2"}) {
    const auto compared = compare("MWD+IFR1", well);
    // The close-station misalignment terms and the tortuosity terms among them.
    for (const char* code : {"XYM3E", "XYM4E", "XCLA", "XCLH", "XYM1", "XYM2", "MBZ", "ABZ", "SAGE"})
      EXPECT_TRUE(compared.count(code)) << well << ": " << code << " not compared";
  }
  EXPECT_GE(compare("MWD+SRGM", "mwd-rev5.example-1").size(), 20u);
}

// The model's deg/hr gyro rates and the RAD constant are read (a sheet of the layout written
// here: two terms), and a variable hddcal does not know is refused at its cell.
TEST(OwsgModels, SheetLayoutVariablesAndUnits) {
  const std::string sheet =
      "A999,TEST\n"
      "OWSG Prefix:,A999,,No,Code,Term Description,Wt.Fn.,Magnitude,Units,Prop.,Depth Formula,Inclination Formula,"
      "Azimuth Formula\n"
      "Revision No:,5.1,,1,GXY-B1R,gyro bias,GXY-B1,0.15,deg/hr,R,0,0,Sin(AzT) / (EarthRate * Cos(Latitude))\n"
      "XCL Tortuosity:,2 deg / 30 m,,2,ABI,axial,ABI,0.004,m/s2,S,0,Tan(90 * RAD - Inc),0\n";
  const ErrorModel m = parse_error_model(sheet, "t.csv");
  ASSERT_EQ(m.terms.size(), 2u);
  EXPECT_NEAR(m.terms[0].magnitude, 0.15 * std::numbers::pi / 180.0, 1e-15);  // rad/hr
  EXPECT_NEAR(*m.info.tortuosity_rad_per_m, 2 * std::numbers::pi / 180.0 / 30.0, 1e-15);
  EXPECT_NEAR(*m.info.revision, 5.1, 1e-12);
  std::string bad = sheet;
  bad.replace(bad.find("EarthRate"), 9, "GyroSpeed");
  try {
    parse_error_model(bad, "t.csv");
    FAIL() << "an unknown variable was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3u);
    EXPECT_NE(std::string(e.what()).find("gyrospeed"), std::string::npos) << e.what();
  }
}
