// hddcal survey RECORDING.csv [--calibration CALIBRATION.json] [--reference REF | --site --date]
//               [--bha BHA.json --interference auto|dual|msa|off [--interference-out EST.json]]
//               [--base-station BASE.min[,MORE.min] [--epoch ISO]] -o SURVEY.csv
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "commands.hpp"
#include "format.hpp"
#include "hddcal/core/calendar_date.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/estimation/field_variation.hpp"
#include "hddcal/io/iaga2002.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/bha_json.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/io/plausibility.hpp"
#include "hddcal/navigation/survey/survey_pipeline.hpp"
#include "hddcal/output/report.hpp"
#include "hddcal/output/survey_report.hpp"
#include "site_option.hpp"

namespace hddcal::cli {

namespace {

struct SurveyArgs {
  std::string input, calibration, output, reference, bha, interference = "off", interference_out, report, epoch;
  std::vector<std::string> base_station;
  double gravity = 0;
  SurveyRunOptions o;
  SiteArgs site;
};

int run_survey(const SurveyArgs* a);

}  // namespace

Action add_survey(CLI::App& app) {
  auto a = std::make_shared<SurveyArgs>();
  app.add_option("recording", a->input, "any recording with acc_* and magK_* columns (CSV)")->required();
  app.add_option("--calibration", a->calibration, "calibration (JSON); without it the raw readings are used");
  app.add_option("-o,--output", a->output, "survey result (CSV)")->required();
  app.add_option("--reference", a->reference,
                 "reference field: TOTAL_nT,DIP_deg, or the site's REFERENCE.json (with its σ where it has them)");
  app.add_option("--reference-gravity", a->gravity, "reference total gravity, mg")->check(positive());
  add_site_options(app, a->site, false);
  app.add_option("--bha", a->bha, "the BHA's geometry (JSON, hddcal.bha.v1): the interference's poles");
  app.add_option("--interference", a->interference,
                 "correct the drill string's interference estimated from the whole run: auto (all there is), dual "
                 "(the magnetometers' difference), msa (against the reference), off")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "dual", "msa", "off"}));
  app.add_option("--interference-out", a->interference_out, "the interference estimate (JSON)");
  app.add_option("--report", a->report,
                 "the run's page (HTML): |B| and dip against the reference before and after, the estimate");
  app.add_option("--acc-sigma", a->o.acc_sigma_mg, "accelerometer noise σ per reading, mg (default: the calibration's)")
      ->check(positive());
  app.add_option("--mag-sigma", a->o.mag_sigma_nT, "magnetometer noise σ per reading, nT (default: the calibration's)")
      ->check(positive());
  app.add_option("--base-station", a->base_station,
                 "a base station's record of the field during the run (IAGA-2002, FILE,FILE): its variation removed "
                 "from each station (time_utc; needs --calibration)")
      ->delimiter(',');
  app.add_option("--epoch", a->epoch, "--base-station: the time the reference holds at, UTC (ISO 8601; default the "
                                      "stations' median)");
  SurveyOptions& s = a->o.survey;
  app.add_option("--max-field-error", s.max_field_error_nT, "limit of |ΔB|, nT")->capture_default_str()->check(non_negative());
  app.add_option("--max-dip-error", s.max_dip_error_deg, "limit of |Δdip|, deg")->capture_default_str()->check(non_negative());
  app.add_option("--max-gravity-error", s.max_gravity_error_mg, "limit of |ΔG|, mg")->capture_default_str()->check(non_negative());
  return [a]() { return run_survey(a.get()); };
}

namespace {

/// The stations of `log` with the base station's variation since the epoch removed.
SensorLog without_variation(const SurveyArgs& a, const SensorLog& log, const std::optional<Calibration>& cal,
                            const SurveyRunOptions& o) {
  if (!cal) throw ArgumentError("--base-station needs --calibration: each station is turned by its calibrated readings");
  set_current_input(a.base_station.front());
  const BaseStationRecord b = read_iaga2002_files(std::vector<std::filesystem::path>(a.base_station.begin(), a.base_station.end()));
  set_current_input(a.input);
  const double epoch = !a.epoch.empty() ? parse_iso_utc(a.epoch) : median_time_utc(log).value_or(0.0);
  FieldVariationOptions fo;
  fo.base_station = &b;
  if (o.declination_deg) fo.declination_deg = rad2deg(wrap_pi(deg2rad(*o.declination_deg)));
  double range = 0.0;
  SensorLog out = remove_field_variation(log, *cal, fo, epoch, &range);
  fmt::print("base station {}: the field's variation since {} removed, up to {:.1f} nT\n", b.code, format_iso_utc(epoch), range);
  return out;
}

/// The estimate's terms and notes, on the terminal.
void print_interference(const InterferenceEstimate& e) {
  if (e.empty()) return;
  fmt::print("interference ({}), noise {:.3g} mg, {:.3g} nT:\n", to_string(e.mode), e.acc_sigma_mg, e.mag_sigma_nT);
  for (const auto& t : e.terms)
    fmt::print("  {:<28} {:>12.4g} ± {:<10.3g} {:<6}{}\n", t.name, t.value, t.sigma, t.unit,
               t.determined ? "" : "  (not determined)");
  for (const auto& n : e.notes) fmt::print("  note: {}\n", n);
}

/// One line on the checks: how many stations pass, and of those that fail, which check and how
/// often, with the limits applied.
void print_checks(const SurveyRun& run) {
  const SurveyOptions& o = run.options;
  if (!o.reference_field_nT && !o.reference_dip_deg && !o.reference_gravity_mg) return;
  std::size_t pass = 0, g = 0, b = 0, d = 0;
  for (const auto& s : run.stations) {
    const SurveyStation& st = s.station;
    pass += st.pass;
    g += st.gravity_error_mg && std::abs(*st.gravity_error_mg) > o.gravity_limit_mg();
    b += st.field_error_nT && std::abs(*st.field_error_nT) > o.field_limit_nT();
    d += st.dip_error_deg && std::abs(*st.dip_error_deg) > o.dip_limit_deg();
  }
  const std::string limits = check_limits_text(o);
  const std::size_t n = run.stations.size();
  if (pass == n) {
    fmt::print("checks: all {} stations pass ({})\n", n, limits);
    return;
  }
  fmt::print("checks: {} of {} stations fail (|g| {}, |B| {}, dip {}; limits {}): see the failed_checks column\n", n - pass,
             n, g, b, d, limits);
}

/// The run's page: per station against its md where the log has one.
std::string run_report(const SensorLog& log, const SurveyRun& run, const std::string& input) {
  ReportInput in;
  in.title = "hddcal survey run: " + input;
  in.generated = generated_line("survey");
  ReportRun r{input, &run, {}};
  for (std::size_t c = 0; c < log.id_names.size(); ++c)
    if (log.id_names[c] == "md_m")
      for (const auto& row : log.rows) r.md_m.push_back(std::strtod(row.ids[c].c_str(), nullptr));
  in.run = r;
  return report_html(in);
}

/// The reference of --reference (numbers or a file) or --site/--date into the options.
void apply_reference(const SurveyArgs& a, SurveyRunOptions& o) {
  const TakenReference r = take_reference(a.reference, a.site);
  o.survey.reference_field_nT = r.field_nT;
  o.survey.reference_dip_deg = r.dip_deg;
  o.reference_field_sigma_nT = r.field_sigma_nT;
  o.reference_dip_sigma_deg = r.dip_sigma_deg;
  o.declination_sigma_deg = r.declination_sigma_deg;
  o.declination_deg = r.declination_deg;
  if (a.gravity > 0) {
    check_reference_gravity(a.gravity, "--reference-gravity:");
    o.survey.reference_gravity_mg = a.gravity;
  }
}

int run_survey(const SurveyArgs* a) {
  check_outputs({a->input, a->calibration, a->bha, a->reference}, {a->output, a->interference_out, a->report});
  if (a->interference == "off")
    refuse_unused({{"--interference-out", !a->interference_out.empty()}, {"--bha", !a->bha.empty()},
                   {"--report", !a->report.empty()}},
                  "with --interference off");
  if (a->base_station.empty()) refuse_unused({{"--epoch", !a->epoch.empty()}}, "without --base-station");
  SurveyRunOptions o = a->o;
  apply_reference(*a, o);
  o.interference.mode = *interference_mode_from_string(a->interference);
  if (!a->bha.empty()) o.interference.bha = read_bha(a->bha);
  o.interference.stop = interrupt_flag();
  o.validate();
  set_current_input(a->input);
  SensorLog log = read_sensor_log(a->input, cli_read_options());
  std::optional<Calibration> cal;
  if (!a->calibration.empty()) cal = read_calibration(a->calibration);
  if (cal) require_triads(*cal, a->calibration, log.triads, a->input);
  if (!a->base_station.empty()) log = without_variation(*a, log, cal, o);
  if (o.interference.bha)
    for (const auto& t : log.triads)
      if (t.kind == TriadKind::Magnetometer &&
          std::find(o.interference.bha->magnetometers.begin(), o.interference.bha->magnetometers.end(), t.name) ==
              o.interference.bha->magnetometers.end())
        throw InputError(a->bha, 0, 0, fmt::format("no position for magnetometer '{}', which {} has", t.name, a->input));
  const SurveyRun run = survey_run(log, cal ? &*cal : nullptr, o);
  std::vector<std::pair<std::filesystem::path, std::string>> files{{a->output, survey_to_csv(log, run)}};
  if (!a->interference_out.empty()) files.emplace_back(a->interference_out, interference_to_json(run.interference));
  if (!a->report.empty()) files.emplace_back(a->report, run_report(log, run, a->input));
  write_outputs(files);
  print_interference(run.interference);
  print_checks(run);
  double sum = 0;
  for (const auto& g : run.spread) {
    fmt::print("roll group {}: {} shots, pointing spread {:.3f}°\n", g.group, g.shots, g.spread_deg);
    sum += g.spread_deg;
  }
  if (!run.spread.empty()) fmt::print("mean pointing spread {:.3f}°\n", sum / static_cast<double>(run.spread.size()));
  return 0;
}

}  // namespace

}  // namespace hddcal::cli
