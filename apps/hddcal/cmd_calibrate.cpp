// hddcal calibrate PROCEDURE.csv -o CALIBRATION.json [--method ml|paper] [--thermal THERMAL.csv [--t-ref C]]
//                  [--report REPORT.html] [--unit SN [--records hddcal.sqlite] [--date YYYY-MM-DD]]
//                  [--base-station BASE.min[,MORE.min] [--declination DEG]] [--start ISO]
#include <fmt/format.h>

#include <algorithm>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "format.hpp"
#include "hddcal/core/calendar_date.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/io/iaga2002.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/estimation/calibrate.hpp"
#include "hddcal/output/report.hpp"
#include "hddcal/records/calibration_records.hpp"
#include "records_options.hpp"

namespace hddcal::cli {
namespace {

/// "NAME=D,NAME=D+xy": triad names and non-linear terms (core/nonlinearity.hpp's
/// parse_nonlinear_shape; ArgumentError naming what is wrong).
std::vector<std::pair<std::string, NonlinearShape>> parse_nonlinear_shapes(const std::string& text) {
  std::vector<std::pair<std::string, NonlinearShape>> out;
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t end = std::min(text.find(',', at), text.size());
    const std::string item = text.substr(at, end - at);
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
      throw ArgumentError(fmt::format("--nonlinear: '{}' is not NAME=D (auto, off, or e.g. acc=3,mag1=1 or acc=4+xy)",
                                      item.substr(0, 40)));
    try {
      out.emplace_back(item.substr(0, eq), parse_nonlinear_shape(item.substr(eq + 1)));
    } catch (const ArgumentError& e) {
      throw ArgumentError(fmt::format("--nonlinear: {}: {}", item.substr(0, eq), e.what()));
    }
    at = end + 1;
  }
  return out;
}

struct CalibrateArgs {
  std::string input, output, report, method = "ml", scalar = "auto", nonlinear = "auto", thermal;
  std::string unit, records, date, start;
  std::vector<std::string> base_station;
  std::optional<double> t_ref, declination;
  double huber = MlOptions{}.huber_sigma, gravity = MlOptions{}.gravity_mg;
  double acc_sigma = 0, mag_sigma = 0;
  bool no_tilt = false, quiet = false;
};

/// The options of the arguments; ArgumentError for one the method does not take.
CalibrationOptions calibration_options(const CalibrateArgs& args, const CLI::App& app) {
  const CalibrateArgs* a = &args;  // as the action's shared arguments are read
  if (a->method == "paper")
    refuse_unused({{"--acc-sigma", app.count("--acc-sigma") > 0},
                   {"--mag-sigma", app.count("--mag-sigma") > 0},
                   {"--scalar", app.count("--scalar") > 0},
                   {"--huber", app.count("--huber") > 0},
                   {"--gravity", app.count("--gravity") > 0},
                   {"--no-tilt", app.count("--no-tilt") > 0},
                   {"--nonlinear", app.count("--nonlinear") > 0}},
                  "with --method paper (it fits the paper's criteria, without noise weights, scalar terms, "
                  "robust loss or tilt)");
  CalibrationOptions o;
  o.method = *method_from_string(a->method);
  o.ml.acc_sigma_mg = a->acc_sigma;
  o.ml.mag_sigma_nT = a->mag_sigma;
  o.ml.estimate_tilt = !a->no_tilt;
  o.ml.scalar = *scalar_mode_from_string(a->scalar);
  o.ml.huber_sigma = a->huber;
  o.ml.gravity_mg = a->gravity;
  o.ml.stop = interrupt_flag();
  if (a->nonlinear == "off") o.ml.nonlinear_auto = false;
  else if (a->nonlinear != "auto") o.ml.nonlinear_shape = parse_nonlinear_shapes(a->nonlinear);
  if (a->thermal.empty()) refuse_unused({{"--t-ref", a->t_ref.has_value()}}, "without --thermal");
  o.thermal.reference_c = a->t_ref;
  if (a->base_station.empty()) refuse_unused({{"--declination", a->declination.has_value()}}, "without --base-station");
  o.field.declination_deg = a->declination;
  o.validate();
  return o;
}

}  // namespace

/// The calibration of the arguments: read, calibrate, write (and store, with --records).
int run_calibrate(const CalibrateArgs& a, const CLI::App& app) {
  CalibrationOptions o = calibration_options(a, app);
  std::vector<std::string> inputs{a.input, a.thermal, a.records.empty() && !a.unit.empty() ? kDefaultRecords : a.records};
  inputs.insert(inputs.end(), a.base_station.begin(), a.base_station.end());
  check_outputs(inputs, {a.output, a.report});
  const double start_utc_s = a.start.empty() ? 0.0 : parse_iso_utc(a.start);
  // The records checked (a foreign or damaged file refused) before any work, but created or
  // written only once the calibration is made: a procedure that fails leaves no records behind.
  std::optional<StoreRequest> store;
  const std::string db = a.records.empty() && !a.unit.empty() ? std::string(kDefaultRecords) : a.records;
  if (!db.empty() || !a.unit.empty() || !a.date.empty()) {
    store = store_request(a.unit, db, a.date, a.input, std::string(64, '0'));
    if (std::filesystem::exists(db)) (void)CalibrationRecords(db, false);
  }
  set_current_input(a.input);
  // One read of the procedure: what is calibrated is what is fingerprinted.
  const std::string text = read_procedure_text(a.input, cli_read_options());
  Recording rec = parse_procedure(text, a.input, cli_read_options());
  if (!a.start.empty()) set_start_utc(rec, start_utc_s);
  if (store) store->procedure_sha256 = sha256_hex(text);
  std::optional<BaseStationRecord> base;
  if (!a.base_station.empty()) {
    std::vector<std::filesystem::path> files(a.base_station.begin(), a.base_station.end());
    set_current_input(a.base_station.front());
    base = read_iaga2002_files(files);
    o.field.base_station = &*base;
    set_current_input(a.input);
  }
  std::optional<Recording> chamber;
  if (!a.thermal.empty()) {
    set_current_input(a.thermal);
    chamber = read_procedure(a.thermal, cli_read_options());
    set_current_input(a.input);
  }
  const Calibration cal = chamber ? calibrate(rec, *chamber, o) : calibrate(rec, o);
  std::vector<std::pair<std::filesystem::path, std::string>> out{{a.output, calibration_to_json(cal, &rec)}};
  if (!a.report.empty()) {
    ReportInput in;
    in.title = "hddcal calibration report: " + rec.source;
    in.generated = generated_line("calibrate --method " + a.method);
    in.calibration = &cal;
    in.recording = &rec;
    in.thermal_recording = chamber ? &*chamber : nullptr;
    out.emplace_back(a.report, report_html(in));
  }
  // All or none: the files staged beside their targets, the calibration stored (committed),
  // then the files renamed into place. A store that fails (a busy or full disk, the procedure
  // stored already) leaves the files that were there as they were.
  std::unique_ptr<CalibrationRecords> records;
  if (store) records = std::make_unique<CalibrationRecords>(db);
  std::int64_t id = 0;
  write_outputs(out, [&] {
    if (records) id = records->store(cal, *store);
  });
  if (!a.quiet) fmt::print("{}", format_calibration_table(cal));
  if (cal.field_variation && !a.quiet)
    fmt::print("field variation removed: {} ({}) over {:.0f} min from {}, up to {:.1f} nT{}\n", cal.field_variation->station,
               cal.field_variation->source, cal.field_variation->duration_s / 60.0, format_iso_utc(cal.field_variation->start_utc_s),
               cal.field_variation->range_nT, cal.field_variation->total_only ? " (F alone: the magnitude)" : "");
  if (records && !a.quiet) fmt::print("stored as record {} of unit {} in {}\n", id, store->unit, db);
  return 0;
}

Action add_calibrate(CLI::App& app) {
  auto a = std::make_shared<CalibrateArgs>();
  app.add_option("procedure", a->input, "procedure recording (CSV, formats.md)")->required();
  app.add_option("-o,--output", a->output, "calibration result (JSON)")->required();
  app.add_option("--method", a->method, "estimator: ml (joint maximum likelihood, default) or paper")
      ->check(CLI::IsMember({"ml", "paper"}));
  app.add_option("--acc-sigma", a->acc_sigma, "accelerometer noise σ per step, mg (default: estimated)")
      ->check(non_negative());
  app.add_option("--mag-sigma", a->mag_sigma, "magnetometer noise σ per step, nT (default: estimated)")
      ->check(non_negative());
  app.add_flag("--no-tilt", a->no_tilt, "ml: do not estimate the turntable tilt");
  app.add_option("--scalar", a->scalar, "ml: also estimate sensitivities and non-orthogonality (auto: with static shots)")
      ->check(CLI::IsMember({"on", "off", "auto"}))->capture_default_str();
  app.add_option("--huber", a->huber, "ml: robust loss threshold on |r|/σ per step (0 = least squares)")
      ->check(non_negative())->capture_default_str();
  app.add_option("--gravity", a->gravity, "ml --scalar: gravity that sets the accelerometer's scale, mg")
      ->check(positive())->capture_default_str();
  app.add_option("--nonlinear", a->nonlinear,
                 "ml, general model: per-axis non-linear terms; auto (cross-validation over the roll groups "
                 "chooses), off, or terms as NAME=D,... (degree 1-4, +xy or +xz for a cross-coupling, e.g. "
                 "acc=4+xy; a study, e.g. out of sample)")
      ->capture_default_str();
  app.add_option("--thermal", a->thermal,
                 "a thermal chamber recording (CSV: static shots with temperature_c at several temperatures): fit each "
                 "triad's offset and sensitivity drift");
  app.add_option("--t-ref", a->t_ref, "--thermal: the procedure's temperature, °C (default: its temperature_c column)")
      ->check(CLI::Range(kMinPlausibleTemperatureC, kMaxPlausibleTemperatureC));
  app.add_option("--report", a->report, "also write the calibration report (HTML, self-contained)");
  app.add_flag("-q,--quiet", a->quiet, "print nothing on success");
  const char* f = "The field's variation (docs/site-field.md)";
  app.add_option("--base-station", a->base_station,
                 "a base station's record of the field during the procedure (IAGA-2002, minute or second files; "
                 "several days as FILE,FILE): its variation removed from the readings (needs each step's time)")
      ->delimiter(',')->group(f);
  app.add_option("--declination", a->declination,
                 "--base-station: the site's declination, deg east, that turns it to magnetic north (default: the base "
                 "station's own)")
      ->check(CLI::Range(-180.0, 180.0))->group(f);
  app.add_option("--start", a->start,
                 "the procedure's start in UTC (ISO 8601, 2026-05-10T14:03:27Z): each step's time_s counts from it")
      ->group(f);
  const char* g = "Calibration records (docs/records.md)";
  app.add_option("--unit", a->unit, "store the calibration under this serial number in the records (docs/records.md)")->group(g);
  app.add_option("--records", a->records, "the records to store it in (SQLite; created where absent; default with --unit: hddcal.sqlite)")
      ->group(g);
  app.add_option("--date", a->date, "the calibration's date, YYYY-MM-DD (default: today, UTC)")->group(g);
  return [a, &app]() { return run_calibrate(*a, app); };
}

}  // namespace hddcal::cli
