// Terminal formatting shared by the subcommands.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "hddcal/core/calibration.hpp"
#include "hddcal/simulation/simulation.hpp"

namespace hddcal::cli {

/// A table of the angles (deg) with 1σ, offsets and residuals, and the flags.
std::string format_calibration_table(const Calibration& cal);

/// The report's "generated" line: the tool, the command and the UTC time.
std::string generated_line(const std::string& command);

/// True when stderr is a terminal (progress lines are shown only there).
bool stderr_is_terminal();

/// Registers the procedure-condition options (noise, step errors, tilt, ...) on `app`,
/// bound to `spec` (whose defaults are the paper's conditions).
void add_condition_options(CLI::App& app, SimulationSpec& spec);

}  // namespace hddcal::cli
