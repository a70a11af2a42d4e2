// hddcal intersect A.stations.csv B.stations.csv [--model MODEL.csv] [--model-b MODEL.csv]
//                  (--reference REFERENCE.json | --site --date) --tie-on-a ... --tie-on-b ...
//                  --ranging RANGING.csv -o A.PATH.csv --path-b B.PATH.csv --meeting MEETING.json
//                  [--ranging-out VERDICTS.csv] [--report R.html]
#include <fmt/format.h>

#include <Eigen/Geometry>

#include "commands.hpp"
#include "format.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/io/bore_stations_csv.hpp"
#include "hddcal/io/error_model_reader.hpp"
#include "hddcal/io/path_fixes.hpp"
#include "hddcal/io/site_reference_json.hpp"
#include "hddcal/navigation/borepath/intersect.hpp"
#include "hddcal/output/intersect_report.hpp"
#include "hddcal/navigation/borepath/bore_path.hpp"
#include "hddcal/output/path_report.hpp"
#include "hddcal/output/report.hpp"
#include "site_option.hpp"

namespace hddcal::cli {
namespace {

struct IntersectArgs {
  std::string a, b, model, model_b, reference, ranging, out_a, out_b, meeting, ranging_out, report;
  std::vector<double> tie_a, tie_b;
  SiteArgs site;
};

/// The page: each bore with its ellipses, then the meeting (both ends, the fixes, B − A's ellipse).
std::string intersect_page(const std::vector<BoreStation>& a, const std::vector<BoreStation>& b, const Intersection& r,
                           const std::vector<RangingFix>& fixes) {
  ReportInput in;
  in.title = "hddcal intersect: two bores meeting";
  in.generated = generated_line("intersect");
  in.path = report_path_data(a, r.a, "bore A (the unit's)");
  in.path_b = report_path_data(b, r.b, "bore B (the coil's)");
  ReportMeeting m;
  constexpr double kLast_m = 60.0;  // each bore's stretch shown at the meeting
  for (std::size_t k = 0; k < a.size(); ++k)
    if (a[k].md_m >= a.back().md_m - kLast_m) m.a_N.push_back(r.a.position_N()[k]);
  for (std::size_t k = 0; k < b.size(); ++k)
    if (b[k].md_m >= b.back().md_m - kLast_m) m.b_N.push_back(r.b.position_N()[k]);
  m.a_end_N = r.meeting.a_end_N, m.b_minus_a = r.meeting.b_minus_a, m.covariance = r.meeting.covariance;
  m.a_azimuth_rad = a.back().azimuth_rad;
  for (std::size_t f = 0; f < fixes.size(); ++f) {
    m.coil_N.push_back(point_at_md(a, r.a.position_N(), fixes[f].md_a).position_N + fixes[f].rel_N);
    m.used.push_back(r.fixes[f].used);
    m.fixes.push_back({fixes[f].md_a, fixes[f].md_b, r.fixes[f].normalised, r.fixes[f].residual_N.norm(), r.fixes[f].used});
  }
  const Meeting& x = r.meeting;
  const auto sd = [&](const Eigen::Vector3d& u) { return std::sqrt(std::max(0.0, u.dot(x.covariance * u))); };
  const Eigen::Vector3d t = bore_tangent(a.back().inclination_rad, a.back().azimuth_rad), right = bore_right(a.back().azimuth_rad);
  m.words = x.words;
  m.numbers = {{"B − A ahead of A's bit", fmt::format("{:.3f} m ± {:.3f} m (1σ)", x.ahead_m, sd(t))},
               {"right", fmt::format("{:.3f} m ± {:.3f} m", x.right_m, sd(right))},
               {"up", fmt::format("{:.3f} m ± {:.3f} m", x.up_m, sd(right.cross(t)))},
               {"the surveys alone", fmt::format("{:.2f} m apart", x.b_minus_a_survey.norm())},
               {"steer", fmt::format("toolface {:.0f}° ({}), {:.2f}°/30 m; inclination {:.2f}°, azimuth {:.2f}°",
                                     x.toolface_deg, x.turn, x.dogleg_deg_per_30m, x.steer_inclination_deg, x.steer_azimuth_deg)},
               {"B's hole at its bit", fmt::format("inclination {:.2f}°, azimuth {:.2f}°", x.b_inclination_deg, x.b_azimuth_deg)},
               {"stab-in angle", fmt::format("{:.1f}°", x.stab_in_deg)},
               {"ranging fixes used", fmt::format("{} of {}", r.used, fixes.size())}};
  in.meeting = m;
  return report_html(in);
}

ErrorModel model_of(const std::string& path) { return path.empty() ? builtin_rev5_model() : load_error_model(path); }

int run_intersect(const IntersectArgs& x) {
  check_outputs({x.a, x.b, x.model, x.model_b, x.reference, x.ranging},
                {x.out_a, x.out_b, x.meeting, x.ranging_out, x.report});
  set_current_input(x.a);
  const SiteReference ref = required_site_reference(x.reference, x.site);
  StationUnits ua, ub;
  const std::vector<BoreStation> a = read_bore_stations(x.a, ref, &ua);
  set_current_input(x.b);
  const std::vector<BoreStation> b = read_bore_stations(x.b, ref, &ub);
  const ErrorModel ma = model_of(x.model), mb = x.model_b.empty() ? ma : model_of(x.model_b);
  IntersectOptions o;
  o.uncertainty_a = options_for(ma);
  o.uncertainty_b = options_for(mb);
  o.tie_on_a = tie_on_from(x.tie_a, ua, "--tie-on-a");
  o.tie_on_b = tie_on_from(x.tie_b, ub, "--tie-on-b");
  set_current_input(x.ranging);
  const std::vector<RangingFix> fixes = read_ranging_fixes(x.ranging, ua, ub);
  const Intersection r = intersect_bores(a, ma, b, mb, ref, o, fixes);
  std::vector<std::pair<std::filesystem::path, std::string>> files{
      {x.out_a, path_to_csv(a, r.a)}, {x.out_b, path_to_csv(b, r.b)}, {x.meeting, meeting_to_json(r, fixes)}};
  if (!x.ranging_out.empty()) files.emplace_back(x.ranging_out, ranging_verdicts_to_csv(fixes, r));
  if (!x.report.empty()) files.emplace_back(x.report, intersect_page(a, b, r, fixes));
  write_outputs(files);
  const Meeting& m = r.meeting;
  const auto sd = [](const Eigen::Matrix3d& c) { return std::sqrt(std::max(0.0, c.trace())); };
  fmt::print("B − A: {:.3f} m ahead, {:.3f} m right, {:.3f} m up of A's bit; |B − A| {:.3f} m, σ {:.3f} m (the surveys "
             "alone: {:.2f} m, σ {:.2f} m)\n",
             m.ahead_m, m.right_m, m.up_m, m.b_minus_a.norm(), sd(m.covariance), m.b_minus_a_survey.norm(),
             sd(m.covariance_survey));
  fmt::print("steer: inclination {:.2f}°, azimuth {:.2f}°, a constant turn of {:.2f}°/30 m onto B's last station, "
             "toolface {:.0f}° ({}); stab-in {:.1f}° off B's hole\n",
             m.steer_inclination_deg, m.steer_azimuth_deg, m.dogleg_deg_per_30m, m.toolface_deg, m.turn, m.stab_in_deg);
  fmt::print("ranging fixes: {} of {} used\n", r.used, fixes.size());
  for (std::size_t f = 0; f < fixes.size(); ++f)
    if (!r.fixes[f].used)
      fmt::print("left out: the fix at md_a {} (line {}): normalised residual {:.1f}\n",
                 fixes[f].md_a_text.empty() ? fmt::format("{:g}", fixes[f].md_a) : fixes[f].md_a_text, fixes[f].line,
                 r.fixes[f].normalised);
  return kExitOk;
}

}  // namespace

Action add_intersect(CLI::App& app) {
  auto a = std::make_shared<IntersectArgs>();
  app.add_option("stations-a", a->a, "bore A's stations (the unit's bore), as path takes them")->required();
  app.add_option("stations-b", a->b, "bore B's stations (the coil's bore), its md from B's entry")->required();
  app.add_option("--model", a->model, "error model: an OWSG table or sheet (CSV), or a shipped model by name (`hddcal models`); default: ISCWSA-MWD-Rev5");
  app.add_option("--model-b", a->model_b, "bore B's error model (default: --model)");
  app.add_option("--reference", a->reference, "site reference data (JSON); or --site and --date");
  add_site_options(app, a->site, false);
  app.add_option("--tie-on-a", a->tie_a, "A's entry: MD,INC,AZ (as its stations read) and NORTH,EAST,TVD (m)")
      ->delimiter(',')->expected(6)->required();
  app.add_option("--tie-on-b", a->tie_b, "B's entry in the same frame: MD,INC,AZ,NORTH,EAST,TVD")
      ->delimiter(',')->expected(6)->required();
  app.add_option("--ranging", a->ranging, "A's ranging fixes of B's coil (RANGING.csv, docs/intersect.md)")->required();
  app.add_option("-o,--output", a->out_a, "bore A's path (CSV, as path --fixes writes it)")->required();
  app.add_option("--path-b", a->out_b, "bore B's path (CSV)")->required();
  app.add_option("--meeting", a->meeting, "B − A with its covariance, in A's frame, and the steer (JSON)")->required();
  app.add_option("--ranging-out", a->ranging_out, "each ranging fix's verdict (CSV)");
  app.add_option("--report", a->report, "the page (HTML): both bores with their ellipses, the meeting with B − A's ellipse");
  return [a]() { return run_intersect(*a); };
}

}  // namespace hddcal::cli
