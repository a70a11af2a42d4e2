// hddcal records DB list [SN]
// hddcal records DB diff SN [--from DATE] [--to DATE] [--json] [--false-alarm 0.01]
// hddcal records DB export OUT_DIR [SN]
#include <fmt/format.h>

#include <algorithm>

#include "commands.hpp"
#include "format.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/io/calibration_json.hpp"
#include "hddcal/output/records_report.hpp"
#include "records_options.hpp"

namespace hddcal::cli {

StoreRequest store_request(const std::string& unit, const std::string& records, const std::string& date,
                           const std::string& procedure, const std::string& sha256) {
  if (unit.empty())
    throw ArgumentError(records.empty() ? "--date: only with --unit, the serial number to store the calibration under"
                                        : "--records: give --unit, the serial number to store the calibration under");
  StoreRequest r;
  r.unit = unit;
  r.date = date.empty() ? today_utc() : date;
  r.source = std::filesystem::path(procedure).filename().string();
  r.procedure_sha256 = sha256;
  r.validate();
  return r;
}

namespace {

struct RecordsArgs {
  std::string db, unit, out_dir;
  DiffOptions diff;
  std::string from, to;
  bool json = false;
};

int run_list(const RecordsArgs& a) {
  const CalibrationRecords r(a.db, false);
  const auto list = r.list(a.unit);
  fmt::print("{}", records_list_text(list));
  fmt::print("{} record{}{}\n", list.size(), list.size() == 1 ? "" : "s", a.unit.empty() ? "" : " of unit " + a.unit);
  return kExitOk;
}

int run_diff(RecordsArgs a) {
  if (!a.from.empty()) a.diff.from_date = a.from;
  if (!a.to.empty()) a.diff.to_date = a.to;
  a.diff.validate();
  const CalibrationRecords r(a.db, false);
  const auto pairs = r.diff(a.unit, a.diff);
  fmt::print("{}", a.json ? records_diff_json(a.unit, pairs) : records_diff_text(a.unit, pairs));
  return kExitOk;
}

int run_export(const RecordsArgs& a) {
  const CalibrationRecords r(a.db, false);
  std::vector<std::string> units;
  for (const auto& rec : r.list(a.unit))
    if (std::find(units.begin(), units.end(), rec.unit) == units.end()) units.push_back(rec.unit);
  if (units.empty()) throw ArgumentError(a.unit.empty() ? "no records to export" : "no record of unit " + a.unit);
  std::vector<CalibrationRecords::History> histories;
  std::vector<std::pair<std::string, std::string>> files;
  for (const auto& u : units) {
    histories.push_back(r.history(u));
    const auto& h = histories.back();
    for (std::size_t i = 0; i < h.records.size(); ++i) {
      throw_if_interrupted();
      const Calibration cal = calibration_from_json(r.calibration_json(h.records[i].id), fmt::format("{} record {}", a.db, h.records[i].id));
      files.emplace_back(fmt::format("certificate-{}.html", h.records[i].id),
                         certificate_html(h, i, cal, generated_line("records export")));
    }
  }
  files.emplace_back("records.csv", records_to_csv(histories));
  write_out_dir(a.out_dir, files);
  fmt::print("{} certificates and records.csv in {}\n", files.size() - 1, a.out_dir);
  return kExitOk;
}

}  // namespace

Action add_records(CLI::App& app) {
  auto a = std::make_shared<RecordsArgs>();
  app.add_option("DB", a->db, "the calibration records (SQLite), as calibrate --unit [--records] wrote them")->required();
  app.require_subcommand(1);
  auto* list = app.add_subcommand("list", "every record, or a unit's: id, unit, date, method, temperature, procedure hash, flags");
  list->add_option("unit", a->unit, "the unit's serial number");
  auto* diff = app.add_subcommand("diff", "a unit's consecutive calibrations compared: each change in σ units, the significant named");
  diff->add_option("unit", a->unit, "the unit's serial number")->required();
  diff->add_option("--from", a->from, "from this date on (YYYY-MM-DD)");
  diff->add_option("--to", a->to, "up to this date (YYYY-MM-DD)");
  diff->add_flag("--json", a->json, "print JSON: {unit, pairs: [{from, to, significant: [...]}]}");
  diff->add_option("--false-alarm", a->diff.false_alarm, "the probability that a pair of an unchanged unit is called changed")
      ->capture_default_str();
  auto* exp = app.add_subcommand("export", "records.csv (every parameter of every record) and one certificate page per calibration");
  exp->add_option("out-dir", a->out_dir, "the folder to write (created; all or none)")->required();
  exp->add_option("unit", a->unit, "only this unit");
  return [a, list, diff, exp]() {
    if (list->parsed()) return run_list(*a);
    if (diff->parsed()) return run_diff(*a);
    (void)exp;
    return run_export(*a);
  };
}

}  // namespace hddcal::cli
