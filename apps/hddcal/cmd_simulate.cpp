// hddcal simulate [--preset paper|random|aligned] -o PROCEDURE.csv [--truth TRUTH.json]
#include <fmt/format.h>

#include "commands.hpp"
#include "format.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/simulation/simulation.hpp"

namespace hddcal::cli {

Action add_simulate(CLI::App& app) {
  struct Args {
    std::string output, truth, log, preset = "paper";
    LogSpec log_spec;
    std::uint64_t seed = 1;
    SimulationSpec spec;
  };
  auto a = std::make_shared<Args>();
  app.add_option("-o,--output", a->output, "procedure recording to write (CSV)")->required();
  app.add_option("--truth", a->truth, "truth to write (JSON)");
  app.add_option("--preset", a->preset, "unit: paper (Table 1), random (±3°), aligned")
      ->check(CLI::IsMember({"paper", "random", "aligned"}))
      ->capture_default_str();
  app.add_option("--seed", a->seed, "random seed")->capture_default_str();
  add_condition_options(app, a->spec);
  app.add_option("--log", a->log, "also write the procedure as a continuous log (CSV, time_s, label, triads)");
  app.add_option("--log-rate", a->log_spec.rate_hz, "log sampling rate, Hz")->capture_default_str()->check(CLI::Range(1.0, 10000.0));
  return [a]() {
    check_outputs({}, {a->output, a->truth, a->log});
    SimulationSpec spec = a->spec;
    spec.triads = simulation_preset(a->preset, a->seed).triads;
    spec.seed = a->seed;
    const Simulation sim = simulate_procedure(spec);
    const std::string csv = recording_to_csv(sim.recording);
    const std::string truth = truth_to_json(sim);
    std::vector<std::pair<std::filesystem::path, std::string>> files{{a->output, csv}};
    if (!a->truth.empty()) files.emplace_back(a->truth, truth);
    if (!a->log.empty()) files.emplace_back(a->log, simulate_log(spec, a->log_spec).csv);
    write_outputs(files);
    return 0;
  };
}

}  // namespace hddcal::cli
