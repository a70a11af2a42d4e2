// The report's data, read back from the page: what it marks and shows must follow from the
// physics of the recording (an injected outlier is found, the corrected axial component is
// constant), and the page must stay well-formed whatever the input's names hold.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "hddcal/core/errors.hpp"
#include "hddcal/io/io.hpp"
#include "estimation/estimators.hpp"
#include "hddcal/estimation/paper_calibrator.hpp"
#include "hddcal/output/report.hpp"
#include "../test_helpers.hpp"

namespace hddcal {
namespace {

nlohmann::json report_data(const std::string& page) {
  const std::string open = "<script type=\"application/json\" id=\"hddcal-data\">";
  const auto a = page.find(open);
  const auto b = page.find("</script>", a);
  EXPECT_NE(a, std::string::npos);
  return nlohmann::json::parse(page.substr(a + open.size(), b - a - open.size()));
}

nlohmann::json report_of(const Calibration& cal, const Recording& rec) {
  ReportInput in;
  in.calibration = &cal;
  in.recording = &rec;
  return report_data(report_html(in));
}

}  // namespace

// A step bumped by 300 nT on mag1 (≈ 40σ of the 8 nT noise) is the one outlier marked, on
// mag1 only; every other step of every triad stays below 5σ.
TEST(Report, MarksTheInjectedOutlierOnly) {
  Recording rec = read_procedure(test::data("paper-unit.procedure.csv"));
  const std::size_t bumped = rec.steps_of(StepKind::Roll)[7];
  rec.steps[bumped].readings[1] += Eigen::Vector3d(0.0, 300.0, 0.0);
  const auto j = report_of(calibrate_ml(rec), rec);
  ASSERT_TRUE(j["residuals"]["available"].get<bool>());
  EXPECT_EQ(j["residuals"]["outliers"].get<int>(), 1);
  for (const auto& t : j["residuals"]["triads"])
    for (const auto& s : t["steps"]) {
      const bool is_bumped = t["name"] == "mag1" && s["rotation"] == "roll" && s["index"] == 7;
      EXPECT_EQ(s["outlier"].get<bool>(), is_bumped) << t["name"] << " " << s["rotation"] << " " << s["index"];
    }
}

// Physics of the plots: in the roll turn the corrected x (the turn's axis) is constant within
// the noise (3σ of the estimated σ), while the raw x swings by the pitch and azimuth
// misalignments (> 0.5° of 1 g ≈ 9 mg for the paper unit's acc, γ = −2.4°).
TEST(Report, CorrectedAxialComponentIsConstant) {
  const Recording rec = read_procedure(test::data("paper-unit.procedure.csv"));
  const Calibration cal = calibrate_ml(rec);
  const auto j = report_of(cal, rec);
  ASSERT_EQ(j["turns"][0]["rotation"], "roll");
  for (const auto& t : j["turns"][0]["triads"]) {
    const double sigma = cal.triad(t["name"]).noise_sigma;
    double lo = 1e300, hi = -1e300, raw_lo = 1e300, raw_hi = -1e300;
    for (const auto& v : t["steps"]["corrected"]) lo = std::min(lo, v[0].get<double>()), hi = std::max(hi, v[0].get<double>());
    for (const auto& v : t["steps"]["raw"]) raw_lo = std::min(raw_lo, v[0].get<double>()), raw_hi = std::max(raw_hi, v[0].get<double>());
    EXPECT_LT(hi - lo, 2 * 3 * sigma) << t["name"];
    if (t["name"] == "acc") {
      EXPECT_GT(raw_hi - raw_lo, 2 * 9.0);
    }
  }
  // Table 1 beside the result for the paper's unit, not for unit B (random ±3°).
  EXPECT_TRUE(j["calibration"]["table1"].get<bool>());
  const Recording b = read_procedure(test::data("unit-b.procedure.csv"));
  EXPECT_FALSE(report_of(calibrate_ml(b), b)["calibration"]["table1"].get<bool>());
}

// The paper's method fits no step angles: no residuals (with the reason), no expected curves,
// the turn plots still drawn at the nominal angles.
TEST(Report, PaperMethodShowsWhatItHas) {
  const Recording rec = read_procedure(test::data("paper-unit.procedure.csv"));
  const auto j = report_of(calibrate_paper(rec), rec);
  EXPECT_FALSE(j["residuals"]["available"].get<bool>());
  EXPECT_NE(j["residuals"]["note"].get<std::string>().find("step angles"), std::string::npos);
  EXPECT_EQ(j["turns"][0]["angle_source"], "nominal");
  EXPECT_TRUE(j["turns"][0]["triads"][0]["curve"].is_null());
  EXPECT_EQ(j["turns"][0]["triads"][0]["steps"]["angle_deg"].size(), 24u);
}

// Names from the input cannot end the data element or inject markup.
TEST(Report, InputNamesCannotBreakThePage) {
  Recording rec = read_procedure(test::data("paper-unit.procedure.csv"));
  rec.source = "</script><script>alert(1)</script>";
  const Calibration cal = calibrate_ml(rec);
  ReportInput in;
  in.title = "<b>" + rec.source;
  in.calibration = &cal;
  in.recording = &rec;
  const std::string page = report_html(in);
  EXPECT_EQ(page.find("<script>alert"), std::string::npos);
  EXPECT_EQ(report_data(page)["source"], rec.source);
  // A calibration of other triads is refused.
  Calibration other = cal;
  other.triads.pop_back();
  in.calibration = &other;
  EXPECT_THROW(report_html(in), ArgumentError);
}

}  // namespace hddcal
