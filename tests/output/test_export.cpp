// The firmware export: the generated C header, compiled and run, corrects a reading exactly as
// TriadCalibration::to_housing does (also with a scalar calibration, where CT = Cᵀ K⁻¹ ≠ Cᵀ),
// and hostile names and texts cannot make it invalid C.
#include "hddcal/output/export.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "hddcal/core/errors.hpp"
#include "hddcal/estimation/calibrate.hpp"
#include "hddcal/io/io.hpp"
#include "../test_helpers.hpp"

using namespace hddcal;

std::string fmt_reading(const Eigen::Vector3d& m);

namespace {

/// A scratch folder removed at the end of the test.
struct Scratch {
  std::filesystem::path dir;
  Scratch() {
    dir = std::filesystem::temp_directory_path() / ("hddcal_export_" + std::to_string(std::rand()) + "_" +
                                                    ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir);
  }
  ~Scratch() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  std::filesystem::path write(const std::string& name, const std::string& text) const {
    std::ofstream(dir / name) << text;
    return dir / name;
  }
};

/// Compiles a C99 program that includes `header` and prints CT (m − o) of the triad `ident`
/// for the reading `m`; returns what it printed.
Eigen::Vector3d corrected_by_header(const Scratch& s, const std::string& header, const std::string& ident,
                                    const Eigen::Vector3d& m) {
  s.write("hddcal_correction.h", header);
  const std::string c = "#include <stdio.h>\n#include \"hddcal_correction.h\"\nint main(void) {\n  const double m[3] = {" +
                        fmt_reading(m) + "};\n  for (int r = 0; r < 3; ++r) {\n    double f = 0;\n"
                        "    for (int c = 0; c < 3; ++c) f += HDDCAL_" + ident + "_CT[r][c] * (m[c] - HDDCAL_" + ident +
                        "_OFFSET[c]);\n    printf(\"%.17g\\n\", f);\n  }\n  return 0;\n}\n";
  s.write("check.c", c);
  const std::string cmd = "cc -std=c99 -Wall -Wextra -Werror -pedantic -I" + s.dir.string() + " " +
                          (s.dir / "check.c").string() + " -o " + (s.dir / "check").string() + " && " +
                          (s.dir / "check").string() + " > " + (s.dir / "out.txt").string();
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(s.dir / "out.txt");
  Eigen::Vector3d f = Eigen::Vector3d::Constant(1e300);
  in >> f[0] >> f[1] >> f[2];
  return f;
}

}  // namespace

std::string fmt_reading(const Eigen::Vector3d& m) {
  std::ostringstream o;
  o.precision(17);
  o << m[0] << ", " << m[1] << ", " << m[2];
  return o.str();
}

// Rotations model (K = I) and general model with K (a real sap6 recording, calibrated linear:
// CT and OFFSET are the linear part): the header's CT and OFFSET give to_housing's
// f_H = Cᵀ K⁻¹ (m − o) to 1e-9 relative (17 significant digits printed).
TEST(Export, HeaderCorrectsLikeToHousing) {
  for (const char* file : {"paper-unit.procedure.csv", "sap6/HC.procedure.csv"}) {
    SCOPED_TRACE(file);
    const Recording rec = read_procedure(test::data(file));
    CalibrationOptions linear;
    linear.ml.nonlinear_auto = false;
    const Calibration cal = calibrate(rec, linear);
    const std::string header = export_c_header(cal, {"SN-1", "2026-01-01", file});
    Scratch s;
    for (const auto& t : cal.triads) {
      const Eigen::Vector3d m = rec.steps.front().readings[static_cast<std::size_t>(&t - cal.triads.data())];
      std::string ident = t.triad.name;
      for (char& ch : ident) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
      const Eigen::Vector3d expected = t.to_housing(m);
      EXPECT_LT((corrected_by_header(s, header, ident, m) - expected).norm(), 1e-9 * expected.norm()) << t.triad.name;
    }
    if (std::string(file).find("sap6") != std::string::npos) {
      EXPECT_TRUE(cal.triads[1].scalar_K.has_value());  // the case where CT is not Cᵀ alone
    }
  }
}

// Texts that would end the comment or inject code stay inside it; the header still compiles.
TEST(Export, HostileTextsStayInTheComment) {
  const Calibration cal = calibrate(read_procedure(test::data("paper-unit.procedure.csv")));
  const std::string header =
      export_c_header(cal, {"x */ #error injected\n/*", "2026\n#error date", "src */ int x = ;"});
  EXPECT_EQ(header.find("*/ #error"), std::string::npos);
  Scratch s;
  const Eigen::Vector3d m(10, 20, 1000);
  EXPECT_LT((corrected_by_header(s, header, "ACC", m) - cal.triads[0].to_housing(m)).norm(), 1e-9 * 1000);
}

// Names that are no C identifier, or that clash in upper case, are refused.
TEST(Export, BadOrClashingNamesAreRefused) {
  Calibration cal = calibrate(read_procedure(test::data("paper-unit.procedure.csv")));
  Calibration bad = cal;
  bad.triads[1].triad.name = "mag-1 x";
  EXPECT_THROW(export_c_header(bad, {}), ArgumentError);
  Calibration clash = cal;
  clash.triads[2].triad.name = "MAG1";
  EXPECT_THROW(export_c_header(clash, {}), ArgumentError);
  Calibration infinite = cal;
  infinite.triads[0].angles_rad[0] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(export_c_header(infinite, {}), ArgumentError);
  EXPECT_THROW(export_json_matrices(infinite, {}), ArgumentError);
}
