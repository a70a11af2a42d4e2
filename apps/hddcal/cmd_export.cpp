// hddcal export CALIBRATION.json --format c-header|json -o OUT [--unit SN] [--date D]
#include <fmt/format.h>

#include <chrono>

#include "commands.hpp"
#include "format.hpp"
#include "hddcal/output/export.hpp"
#include "hddcal/io/io.hpp"

namespace hddcal::cli {

Action add_export(CLI::App& app) {
  struct Args {
    std::string input, output, format = "c-header";
    ExportIdentity id;
  };
  auto a = std::make_shared<Args>();
  app.add_option("calibration", a->input, "calibration (JSON)")->required();
  app.add_option("--format", a->format, "c-header or json")->check(CLI::IsMember({"c-header", "json"}))->capture_default_str();
  app.add_option("-o,--output", a->output, "file to write")->required();
  app.add_option("--unit", a->id.unit, "unit identity (serial number) for the comment");
  app.add_option("--date", a->id.date, "calibration date YYYY-MM-DD (default: today, UTC)")->check(iso_date());
  return [a]() {
    check_outputs({a->input}, {a->output});
    set_current_input(a->input);
    const Calibration cal = read_calibration(a->input);
    ExportIdentity id = a->id;
    id.source = a->input;
    if (id.date.empty()) {
      const auto today = std::chrono::floor<std::chrono::days>(std::chrono::system_clock::now());
      const std::chrono::year_month_day ymd{today};
      id.date = fmt::format("{:04}-{:02}-{:02}", static_cast<int>(ymd.year()), static_cast<unsigned>(ymd.month()),
                            static_cast<unsigned>(ymd.day()));
    }
    write_outputs({{a->output, a->format == "json" ? export_json_matrices(cal, id) : export_c_header(cal, id)}});
    return 0;
  };
}

}  // namespace hddcal::cli
