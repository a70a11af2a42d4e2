// The hddcal command-line tool: one file per subcommand, each parse → library call → format.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace hddcal::cli {

/// A subcommand registers its options on `app` and returns the action to run.
using Action = std::function<int()>;

Action add_calibrate(CLI::App& app);
Action add_simulate(CLI::App& app);
Action add_montecarlo(CLI::App& app);
Action add_demo(CLI::App& app);
Action add_survey(CLI::App& app);
Action add_track(CLI::App& app);
Action add_export(CLI::App& app);
Action add_report(CLI::App& app);
Action add_segment(CLI::App& app);
Action add_path(CLI::App& app);
Action add_reference(CLI::App& app);
Action add_job(CLI::App& app);
Action add_intersect(CLI::App& app);
Action add_separation(CLI::App& app);
Action add_records(CLI::App& app);
Action add_models(CLI::App& app);
Action add_export_path(CLI::App& app);
Action add_steer(CLI::App& app);

/// The input file a command is working on, to name it in error lines that are not bound to
/// a line of the file (e.g. "the recording has no azimuth rotation").
void set_current_input(const std::string& path);

}  // namespace hddcal::cli
