#include "hddcal/output/intersect_report.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "hddcal/core/errors.hpp"
#include "hddcal/io/csv_field.hpp"

namespace hddcal {
namespace {

nlohmann::ordered_json vector_json(const Eigen::Vector3d& v, const Eigen::Matrix3d* cov) {
  nlohmann::ordered_json j = {{"north_m", v.x()}, {"east_m", v.y()}, {"tvd_m", v.z()}};
  if (cov) {
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    for (int r = 0; r < 3; ++r) rows.push_back({(*cov)(r, 0), (*cov)(r, 1), (*cov)(r, 2)});
    j["covariance_m2"] = rows;
  }
  return j;
}

}  // namespace

std::string meeting_to_json(const Intersection& x, const std::vector<RangingFix>& fixes) {
  if (fixes.size() != x.fixes.size()) throw ArgumentError("meeting_to_json: one verdict per ranging fix is needed");
  const Meeting& m = x.meeting;
  nlohmann::ordered_json j;
  j["format"] = "hddcal.meeting.v1";
  nlohmann::ordered_json a = vector_json(m.a_end_N, nullptr), b = vector_json(m.b_end_N, nullptr);
  // "md" as each bore's stations write it (their depth units), "md_m" in metres.
  const auto written = [](const std::string& text, double md_m) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    return !text.empty() && end && *end == '\0' && std::isfinite(v) ? v : md_m;
  };
  a["md"] = written(m.a_md_text, m.a_md_m), b["md"] = written(m.b_md_text, m.b_md_m);
  a["md_m"] = m.a_md_m, b["md_m"] = m.b_md_m;
  j["a_end"] = a;
  j["b_end"] = b;
  j["b_minus_a"] = vector_json(m.b_minus_a, &m.covariance);
  j["b_minus_a_survey_only"] = vector_json(m.b_minus_a_survey, &m.covariance_survey);
  j["in_a_frame"] = {{"ahead_m", m.ahead_m}, {"right_m", m.right_m}, {"up_m", m.up_m}};
  j["steer"] = {{"inclination_deg", m.steer_inclination_deg}, {"azimuth_deg", m.steer_azimuth_deg},
                {"dogleg_deg_per_30m", m.dogleg_deg_per_30m}, {"toolface_deg", m.toolface_deg}, {"turn", m.turn}};
  j["b_hole"] = {{"inclination_deg", m.b_inclination_deg}, {"azimuth_deg", m.b_azimuth_deg}};
  j["stab_in_deg"] = m.stab_in_deg;
  j["in_words"] = m.words;
  j["fixes_used"] = x.used;
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (std::size_t f = 0; f < fixes.size(); ++f)
    if (!x.fixes[f].used)
      out.push_back({{"md_a", written(fixes[f].md_a_text, fixes[f].md_a)}, {"md_a_m", fixes[f].md_a},
                     {"normalised_residual", x.fixes[f].normalised}});
  j["fixes_left_out"] = out;
  return j.dump(2) + "\n";
}

std::string ranging_verdicts_to_csv(const std::vector<RangingFix>& fixes, const Intersection& x) {
  if (fixes.size() != x.fixes.size()) throw ArgumentError("ranging_verdicts_to_csv: one verdict per ranging fix is needed");
  // Both md in metres, named so (as RANGING.csv's writer).
  std::string out =
      "md_a_m,md_b_m,used,normalised_residual,chi2_probability,residual_north_m,residual_east_m,residual_down_m\n";
  for (std::size_t f = 0; f < fixes.size(); ++f) {
    const FixResult& r = x.fixes[f];
    out += fmt::format("{},{},{},{:.4g},{:.4g},{:.4f},{:.4f},{:.4f}\n", fixes[f].md_a, fixes[f].md_b, r.used ? 1 : 0, r.normalised, r.chi2_probability, r.residual_N.x(), r.residual_N.y(),
                       r.residual_N.z());
  }
  return out;
}

}  // namespace hddcal
