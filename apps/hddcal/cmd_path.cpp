// hddcal path STATIONS.csv --model MODEL.csv --reference REFERENCE.json -o PATH.csv
//            [--per-source SOURCES.csv] [--plan PLAN.csv] [--model-info INFO.json]
//            [--fixes FIXES.csv [--fixes-out VERDICTS.csv]]
#include <fmt/format.h>

#include <filesystem>

#include "commands.hpp"
#include "format.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/io/site_reference_json.hpp"
#include "hddcal/io/bore_stations_csv.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/csv_field.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/io/path_fixes.hpp"
#include "hddcal/navigation/borepath/bore_path.hpp"
#include "hddcal/navigation/horizontal_ellipse.hpp"
#include "hddcal/navigation/borepath/path_pipeline.hpp"
#include "hddcal/navigation/borepath/path_uncertainty.hpp"
#include "hddcal/output/path_report.hpp"
#include "hddcal/output/report.hpp"
#include "site_option.hpp"

namespace hddcal::cli {

namespace {

struct PathArgs {
  std::string stations, model, model_info, reference, output, per_source, plan, report, fixes, fixes_out;
  std::vector<double> tie_on, plan_tie_on;
  SiteArgs site;
  bool as_printed = false;
  double tortuosity_deg_per_100ft = 0.0;
};


void print_last_station(const std::vector<BoreStation>& stations, const std::vector<Eigen::Vector3d>& position,
                        const std::vector<Eigen::Matrix3d>& covariance, const char* label) {
  const HorizontalEllipse e = horizontal_ellipse_95(covariance.back());
  fmt::print("{}{} stations to md {}: north {:.2f} m, east {:.2f} m, tvd {:.2f} m; 95 % ellipse {:.2f} × {:.2f} m at "
             "{:.1f}°, σ vertical {:.2f} m\n",
             label, stations.size(), stations.back().md_text, position.back().x(), position.back().y(),
             position.back().z(), e.major_m, e.minor_m, e.azimuth_deg, std::sqrt(std::max(0.0, covariance.back()(2, 2))));
}

void print_fixes(const std::vector<PathFix>& fixes, const FusedPath& f, const FusionOptions& o) {
  fmt::print("fixes: {} of {} used (a fix is left out when its leave-one-out χ²(3) probability is below {:g})\n", f.used,
             fixes.size(), o.outlier_probability);
  for (std::size_t i = 0; i < fixes.size(); ++i)
    if (!f.fixes[i].used)
      fmt::print("left out: the fix at md {} (line {}): it lies {:.2f} m from where the path and the other fixes put it, "
                 "normalised residual {:.1f}\n",
                 fixes[i].md_text, fixes[i].line, f.fixes[i].residual_N.norm(), f.fixes[i].normalised);
}

int run_path(const PathArgs& a) {
  check_outputs({a.stations, a.model, a.model_info, a.reference, a.plan, a.fixes}, {a.output, a.per_source, a.report, a.fixes_out});
  if (!a.fixes_out.empty() && a.fixes.empty()) throw ArgumentError("--fixes-out: without --fixes there are no fixes");
  set_current_input(a.stations);
  const SiteReference ref = required_site_reference(a.reference, a.site);
  if (a.model.empty()) refuse_unused({{"--model-info", !a.model_info.empty()}, {"--as-printed", a.as_printed}}, "without --model");
  // Without --model the ISCWSA MWD Rev5 model compiled in.
  ErrorModel model = a.model.empty() ? builtin_rev5_model() : load_error_model(a.model, !a.as_printed);
  const std::string info = a.model_info.empty() && !a.model.empty() ? existing_model_info_beside(a.model) : a.model_info;
  if (!info.empty()) model.info = read_error_model_info(info);
  const std::string model_name = a.model.empty() ? std::string("built-in") : a.model;
  StationUnits units, plan_units;
  const std::vector<BoreStation> stations = read_bore_stations(a.stations, ref, &units);
  std::vector<BoreStation> plan;
  if (!a.plan.empty()) plan = read_bore_stations(a.plan, ref, &plan_units);
  std::vector<PathFix> fixes;
  if (!a.fixes.empty()) fixes = read_path_fixes(a.fixes, units);
  BorePathOptions o;
  o.uncertainty = options_for(model);
  o.uncertainty.per_source = !a.per_source.empty();
  if (a.tortuosity_deg_per_100ft > 0) {
    // 1°/100 ft is the workbooks' default; 100°/100 ft is a course bent into a circle of 17 m.
    if (a.tortuosity_deg_per_100ft > 100)
      throw ArgumentError(fmt::format("--tortuosity: {:g}°/100 ft is beyond any bore (at most 100)", a.tortuosity_deg_per_100ft));
    o.uncertainty.tortuosity_rad_per_m = deg2rad(a.tortuosity_deg_per_100ft) / (100 * 0.3048);
  }
  if (!a.tie_on.empty()) o.tie_on = tie_on_from(a.tie_on, units, "--tie-on");
  if (!a.plan_tie_on.empty()) o.plan_tie_on = tie_on_from(a.plan_tie_on, plan_units, "--plan-tie-on");
  o.fusion.stop = interrupt_flag();
  // Fixes that contradict the survey are the fixes' file's to name.
  if (!fixes.empty()) set_current_input(a.fixes);
  const BorePath bp = compute_bore_path(stations, model, ref, o, plan, fixes);
  const PathUncertainty& u = bp.survey;
  std::vector<std::pair<std::filesystem::path, std::string>> files{{a.output, path_to_csv(stations, bp)}};
  if (!a.per_source.empty()) files.emplace_back(a.per_source, path_sources_to_csv(stations, u));
  if (!a.fixes_out.empty()) files.emplace_back(a.fixes_out, fix_verdicts_to_csv(fixes, *bp.fused));
  if (!a.report.empty()) {
    ReportInput r;
    r.title = "hddcal bore path report";
    r.generated = generated_line("path");
    r.path = report_path_data(stations, bp,
                              fmt::format("{} with {}", std::filesystem::path(a.stations).filename().string(),
                                          model.info.name.empty() ? std::filesystem::path(model_name).filename().string()
                                                                  : model.info.name),
                              fixes);
    files.emplace_back(a.report, report_html(r));
  }
  write_outputs(files);

  for (const auto& t : model.terms)
    if (!t.erratum.empty()) fmt::print("note: {} line {}: {}\n", model_name, t.line, t.erratum);
  fmt::print("model {}{}: {} terms; first course {}, tortuosity {:.6g} rad/m\n", model_name,
             model.info.name.empty() ? "" : " (" + model.info.name + ")", model.terms.size(),
             o.uncertainty.first_course == FirstCourse::WholeCourse ? "whole (Rev5)" : "half (Rev4)",
             o.uncertainty.tortuosity_rad_per_m);
  if (!units.left_out.empty())
    fmt::print("left out: {} station{} that fail their checks: {}\n", units.left_out.size(),
               units.left_out.size() == 1 ? "" : "s", fmt::join(units.left_out, ", "));
  print_last_station(stations, u.position_N, u.covariance_N, bp.fused ? "survey only: " : "");
  if (bp.fused) {
    print_last_station(stations, bp.fused->position_N, bp.fused->covariance_N, "fused:       ");
    print_fixes(fixes, *bp.fused, o.fusion);
  }
  return kExitOk;
}

}  // namespace

Action add_path(CLI::App& app) {
  auto a = std::make_shared<PathArgs>();
  app.add_option("stations", a->stations, "survey stations: md,inclination_deg,azimuth_true_deg, or a survey result with md_m")
      ->required();
  app.add_option("--model", a->model, "error model: an OWSG table or sheet (CSV), or a shipped model by name (`hddcal models`); default: ISCWSA-MWD-Rev5");
  app.add_option("--reference", a->reference, "site reference data (JSON); or --site and --date");
  add_site_options(app, a->site, false);
  app.add_option("-o,--output", a->output, "positions and covariances per station (CSV)")->required();
  app.add_option("--per-source", a->per_source, "every source's covariance per station (CSV)");
  app.add_option("--fixes", a->fixes,
                 "coil fixes (CSV, docs/formats.md): every station conditioned on them; PATH.csv gets the fused path and "
                 "the survey-only one beside it");
  app.add_option("--fixes-out", a->fixes_out, "each fix's verdict: used or left out, its normalised residual (CSV)");
  app.add_option("--plan", a->plan, "the designed path, stations as the survey's (CSV): deviations in metres and σ");
  app.add_option("--report", a->report, "HTML report: plan view and vertical section with the 95 % ellipses");
  app.add_option("--model-info", a->model_info,
                 "the model's header (JSON); default: MODEL.model-info.json beside a MODEL.model.csv");
  app.add_option("--tie-on", a->tie_on,
                 "where the path starts: MD,INC,AZ (as a stations row reads) and NORTH,EAST,TVD (m); "
                 "default: the first station at (0, 0, 0)")
      ->delimiter(',')
      ->expected(6);
  app.add_option("--plan-tie-on", a->plan_tie_on,
                 "where the plan starts, as --tie-on; default: the plan tied to the survey's start")
      ->delimiter(',')
      ->expected(6);
  app.add_flag("--as-printed", a->as_printed, "take the table as printed (no correction of known errata)");
  app.add_option("--tortuosity", a->tortuosity_deg_per_100ft,
                 "tortuosity of the course-length terms, deg/100 ft (default: the model header's, else 1)")
      ->check(positive());
  return [a]() { return run_path(*a); };
}

}  // namespace hddcal::cli
