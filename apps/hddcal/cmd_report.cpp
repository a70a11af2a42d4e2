// hddcal report CALIBRATION.json PROCEDURE.csv -o REPORT.html
#include <fmt/format.h>

#include <cctype>
#include <filesystem>
#include <fstream>

#include "commands.hpp"
#include "format.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/output/report.hpp"

namespace hddcal::cli {

namespace {

/// Whether a file's first non-blank byte opens a JSON value (the kind of file, not its validity).
bool looks_like_json(const std::string& path) {
  // Only a regular file is opened here: opening a FIFO would block until a writer came (the
  // readers refuse anything else with its own line).
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return false;
  std::ifstream in(path, std::ios::binary);
  char c = 0;
  while (in.get(c))
    if (!std::isspace(static_cast<unsigned char>(c))) return c == '{' || c == '[';
  return false;
}

/// A calibration made from another recording than the one given: said on stderr (the report is
/// still written; its residuals are then of another recording).
void warn_other_recording(const Calibration& cal, const Recording& rec) {
  const std::string made = std::filesystem::path(cal.source).filename().string();
  const std::string given = std::filesystem::path(rec.source).filename().string();
  const bool other_name = !made.empty() && made != given;
  const bool other_steps = !cal.step_fits.empty() && cal.step_fits.size() != rec.steps.size();
  if (other_name || other_steps)
    fmt::print(stderr, "hddcal: warning: the calibration was made from {} ({} steps), not from {} ({} steps): the "
               "report compares it with another recording\n",
               made.empty() ? "another recording" : made, cal.step_fits.size(), given, rec.steps.size());
}

}  // namespace

Action add_report(CLI::App& app) {
  struct Args {
    std::string calibration, procedure, output;
  };
  auto a = std::make_shared<Args>();
  app.add_option("calibration", a->calibration, "calibration (JSON, formats.md)")->required();
  app.add_option("procedure", a->procedure, "the procedure recording it came from (CSV)")->required();
  app.add_option("-o,--output", a->output, "report to write (HTML, self-contained)")->required();
  return [a]() {
    check_outputs({a->calibration, a->procedure}, {a->output});
    if (!looks_like_json(a->calibration) && looks_like_json(a->procedure))
      throw ArgumentError(fmt::format("the arguments are swapped: report takes the calibration first ({} is JSON), "
                                      "then the procedure it came from",
                                      a->procedure));
    set_current_input(a->calibration);
    const Calibration cal = read_calibration(a->calibration);
    set_current_input(a->procedure);
    const Recording rec = read_procedure(a->procedure, cli_read_options());
    warn_other_recording(cal, rec);
    ReportInput in;
    in.title = "hddcal calibration report: " + rec.source;
    in.generated = generated_line("report " + a->calibration);
    in.calibration = &cal;
    in.recording = &rec;
    write_outputs({{a->output, report_html(in)}});
    return 0;
  };
}

}  // namespace hddcal::cli
