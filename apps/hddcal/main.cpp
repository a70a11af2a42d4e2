// hddcal: misalignment calibration and navigation for HDD sensor units.
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <glog/logging.h>

#include <map>
#include <new>

#include "commands.hpp"
#include "format.hpp"
#include "hddcal/core/edit_distance.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/core/version.hpp"

namespace hddcal::cli {
namespace {
std::string g_input;
}
void set_current_input(const std::string& path) { g_input = path; }
}  // namespace hddcal::cli

namespace {

/// For a first argument that is no subcommand: "unknown subcommand 'x'" with the nearest one
/// (by edit distance ≤ 3); empty for a known one.
std::string misspelt_subcommand(CLI::App& app, const std::string& word) {
  const auto subcommands = app.get_subcommands({});
  std::string nearest;
  std::size_t best = std::string::npos;
  for (const auto* sub : subcommands) {
    if (sub->get_name() == word) return {};
    const std::size_t d = hddcal::edit_distance(word, sub->get_name());
    if (d < best) best = d, nearest = sub->get_name();
  }
  return fmt::format("unknown subcommand '{}'{} (see --help)", hddcal::excerpt(word),
                     best <= 3 ? fmt::format("; did you mean '{}'?", nearest) : std::string());
}

/// The library names its own parameters in its messages; the terminal gets the flag beside
/// each: "give the coil moment" → "give the coil moment (--coil-moment)".
std::string with_flags(std::string message) {
  static const std::pair<const char*, const char*> kFlags[] = {
      {"the coil moment", "--coil-moment"},
      {"the magnetometer positions", "--mag-positions"},
      {"a window length", "--window SECONDS"},
      {"a longer window length", "--window"},
      {"the site's reference", "--reference, or --site and --date"},
      {"the non-linear terms", "--nonlinear"},
  };
  for (const auto& [phrase, flag] : kFlags) {
    const std::size_t at = message.find(phrase);
    if (at == std::string::npos) continue;
    const std::size_t end = at + std::string_view(phrase).size();
    if (message.compare(end, 2, " (") == 0 && message.compare(end + 2, 2, "--") == 0) continue;
    // Within parentheses already: "(the site's reference: --reference, ...)".
    message.insert(end, end < message.size() && message[end] == ')' ? fmt::format(": {}", flag) : fmt::format(" ({})", flag));
    break;
  }
  return message;
}

/// Every subcommand with its action.
void add_subcommands(CLI::App& app, std::map<CLI::App*, hddcal::cli::Action>& actions) {
  using namespace hddcal;
  auto add = [&](const char* name, const char* help, cli::Action (*fn)(CLI::App&)) {
    auto* sub = app.add_subcommand(name, help);
    actions[sub] = fn(*sub);
  };
  add("calibrate", "estimate misalignments and offsets from a procedure recording", cli::add_calibrate);
  add("simulate", "simulate a calibration procedure with known truth", cli::add_simulate);
  add("montecarlo", "Monte Carlo of the estimators against the Cramér–Rao bound", cli::add_montecarlo);
  add("survey", "orientation and survey checks of every row of a recording", cli::add_survey);
  add("track", "locate the excitation coil for every epoch of a tracking recording", cli::add_track);
  add("export", "write the correction for a firmware (C header) or as JSON matrices", cli::add_export);
  add("export-path", "the as-built: a path placed in the project's coordinates (PROJ) as CSV, GeoJSON, KML, DXF or LandXML", cli::add_export_path);
  add("path", "bore path by minimum curvature and its uncertainty from an error model (ISCWSA)", cli::add_path);
  add("reference", "the site's reference field (total, dip, declination with their 1σ) from the WMM2025", cli::add_reference);
  add("segment", "find, average and label the static intervals of a continuous log", cli::add_segment);
  add("intersect", "two drill heads meeting: both bores conditioned on the ranging fixes, B − A and the steer", cli::add_intersect);
  add("separation", "ISCWSA's separation factor of a bore against an existing line, every station", cli::add_separation);
  add("models", "the tool error models shipped by name (ISCWSA MWD Rev5, the OWSG Set A MWD models)", cli::add_models);
  add("records", "a unit's calibration history: list, diff (what changed, in σ units), export (CSV, certificates)", cli::add_records);
  add("steer", "the driller's screen while the bore is drilled: the job taken in as it grows, served to a page", cli::add_steer);
  add("job", "the crossing as one job: from the unit's raw recordings to the fused path", cli::add_job);
  add("report", "write the HTML report of a calibration and its procedure", cli::add_report);
  add("demo", "the paper's experiment end to end on a simulated unit", cli::add_demo);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace hddcal;
  // Ceres reports through glog, to stderr by default. The library sets no process-wide log
  // state (every solve is already SILENT); the CLI keeps what glog would still print (a
  // solver's warnings) off the terminal: only fatal messages (a failed check, then abort).
  FLAGS_minloglevel = google::GLOG_FATAL;
  FLAGS_stderrthreshold = google::GLOG_FATAL;
  FLAGS_logtostderr = false;
  CLI::App app{"hddcal: misalignment calibration and navigation of HDD sensor units"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("hddcal ") + hddcal::kVersion);
  std::map<CLI::App*, cli::Action> actions;
  add_subcommands(app, actions);
  // A misspelt subcommand is named with the nearest one (CLI11 would only say the argument
  // was not expected).
  if (argc > 1 && argv[1][0] != '-' && !misspelt_subcommand(app, argv[1]).empty()) {
    fmt::print(stderr, "hddcal: {}\n", misspelt_subcommand(app, argv[1]));
    return cli::kExitUsage;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    fmt::print(stderr, "hddcal: {} (see --help)\n", e.what());
    return cli::kExitUsage;
  }
  auto where = [](const std::string& msg) {
    return with_flags(cli::g_input.empty() ? msg : fmt::format("{}: {}", cli::g_input, msg));
  };
  cli::install_interrupt_handler();
  try {
    for (auto* sub : app.get_subcommands()) return actions.at(sub)();
  } catch (const Interrupted&) {
    fmt::print(stderr, "hddcal: interrupted; no output written\n");
    return cli::interrupt_exit_status();
  } catch (const InputError& e) {
    fmt::print(stderr, "hddcal: {}\n", with_flags(e.what()));
    return cli::kExitBadInput;
  } catch (const ObservabilityError& e) {
    fmt::print(stderr, "hddcal: {}\n", where(e.what()));
    return cli::kExitNotDetermined;
  } catch (const InconsistentError& e) {
    fmt::print(stderr, "hddcal: {}\n", where(e.what()));
    return cli::kExitNotDetermined;
  } catch (const SolverError& e) {
    fmt::print(stderr, "hddcal: {}\n", where(e.what()));
    return cli::kExitSolver;
  } catch (const ArgumentError& e) {
    fmt::print(stderr, "hddcal: {}\n", with_flags(e.what()));
    return cli::kExitUsage;
  } catch (const std::bad_alloc&) {
    fmt::print(stderr, "hddcal: {}\n", where("out of memory: the input or the sizes asked for need more than this machine has"));
    return cli::kExitError;
  } catch (const std::exception& e) {
    fmt::print(stderr, "hddcal: {}\n", where(e.what()));
    return cli::kExitError;
  }
  return cli::kExitOk;
}
