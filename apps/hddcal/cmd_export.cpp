// hddcal export CALIBRATION.json --format c-header|json|owsg -o OUT [--unit SN] [--date D] [--base MODEL.csv]
//               [--interference EST.json]
#include <fmt/format.h>

#include <chrono>
#include <filesystem>

#include "commands.hpp"
#include "format.hpp"
#include "hddcal/core/calendar_date.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/output/export.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/io/interference_json.hpp"
#include "hddcal/navigation/borepath/tool_model.hpp"

namespace hddcal::cli {

namespace {

std::string today_utc() {
  const auto today = std::chrono::floor<std::chrono::days>(std::chrono::system_clock::now());
  const std::chrono::year_month_day ymd{today};
  return calendar_date(static_cast<int>(ymd.year()), static_cast<int>(static_cast<unsigned>(ymd.month())),
                       static_cast<int>(static_cast<unsigned>(ymd.day())))
      .to_string();
}

/// The tool model: MODEL.csv, and its header beside it when the name ends in .model.csv.
int export_owsg(const std::string& input, const std::string& output, const std::string& base_path,
                const std::string& base_info, const std::string& interference, ExportIdentity id) {
  const std::string info_out = model_info_beside(output);
  check_outputs({input, base_path, base_info, interference}, {output, info_out});
  ToolModelOptions options;
  if (!interference.empty()) options.axial_interference_nT = read_interference_summary(interference).mean_axial_sigma_nT;
  set_current_input(input);
  const Calibration cal = read_calibration(input);
  ErrorModel base;
  if (base_path.empty()) {
    if (!base_info.empty()) throw ArgumentError("--base-info needs --base");
    base = builtin_rev5_model();
  } else {
    base = read_error_model(base_path);
    const std::string info = base_info.empty() ? existing_model_info_beside(base_path) : base_info;
    if (!info.empty()) base.info = read_error_model_info(info);
  }
  ToolModel tm;
  try {
    tm = tool_error_model(cal, base, options);
  } catch (const ArgumentError& e) {
    throw InputError(input, 0, 0, e.what());
  }
  id.source = input;
  if (id.date.empty()) id.date = today_utc();
  std::vector<std::pair<std::filesystem::path, std::string>> files{{output, error_model_to_csv(tm.model)}};
  if (!info_out.empty()) files.emplace_back(info_out, export_owsg_model_info(tm.model, id));
  write_outputs(files);
  fmt::print("{:<12} {:>12} {:>12}  {}\n", "term", "base", "this unit", "from");
  for (const auto& r : tm.replaced)
    fmt::print("{:<12} {:>12.4g} {:>12.4g}  {} ({})\n", r.code, r.base_magnitude, r.own_magnitude, r.from, r.unit);
  return 0;
}

}  // namespace

Action add_export(CLI::App& app) {
  struct Args {
    std::string input, output, format = "c-header", base, base_info, interference;
    ExportIdentity id;
  };
  auto a = std::make_shared<Args>();
  app.add_option("calibration", a->input, "calibration (JSON)")->required();
  app.add_option("--format", a->format, "c-header, json, or owsg (the unit's survey tool model, an OWSG table)")
      ->check(CLI::IsMember({"c-header", "json", "owsg"}))
      ->capture_default_str();
  app.add_option("--base", a->base, "owsg: the model whose other terms the tool model keeps (default: ISCWSA MWD Rev5)");
  app.add_option("--base-info", a->base_info, "owsg: the base model's header (default: BASE.model-info.json beside it)");
  app.add_option("--interference", a->interference,
                 "owsg: a run's interference estimate (JSON, survey --interference-out): AMIL sized by what it left");
  app.add_option("-o,--output", a->output, "file to write")->required();
  app.add_option("--unit", a->id.unit, "unit identity (serial number) for the comment");
  app.add_option("--date", a->id.date, "calibration date YYYY-MM-DD (default: today, UTC)")->check(iso_date());
  return [a]() {
    if (a->format == "owsg") return export_owsg(a->input, a->output, a->base, a->base_info, a->interference, a->id);
    refuse_unused({{"--base", !a->base.empty()}, {"--base-info", !a->base_info.empty()},
                   {"--interference", !a->interference.empty()}},
                  "unless --format owsg");
    check_outputs({a->input}, {a->output});
    set_current_input(a->input);
    const Calibration cal = read_calibration(a->input);
    ExportIdentity id = a->id;
    id.source = a->input;
    if (id.date.empty()) id.date = today_utc();
    write_outputs({{a->output, a->format == "json" ? export_json_matrices(cal, id) : export_c_header(cal, id)}});
    return 0;
  };
}

}  // namespace hddcal::cli
