// Terminal formatting shared by the subcommands.
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "hddcal/core/calibration.hpp"
#include "hddcal/io/plausibility.hpp"
#include "hddcal/simulation/simulation.hpp"

namespace hddcal::cli {

/// A table of the angles (deg) with 1σ, offsets and residuals, and the flags.
std::string format_calibration_table(const Calibration& cal);

/// The report's "generated" line: the tool, the command and the UTC time.
std::string generated_line(const std::string& command);

/// The exit codes of every subcommand (README, "Exit status").
enum ExitCode : int {
  kExitOk = 0,
  kExitError = 1,          ///< an unexpected failure
  kExitBadInput = 2,       ///< an input file is unreadable or does not follow formats.md
  kExitNotDetermined = 3,  ///< the recording cannot determine what was asked, or the inputs contradict each other
  kExitSolver = 4,         ///< the numerical solver failed
  kExitUsage = 64,         ///< bad options or arguments (sysexits' EX_USAGE)
  kExitInterrupted = 130,  ///< stopped by SIGINT (Ctrl-C; SIGTERM: 143, 128 + the signal); no output written
};

/// Catches SIGINT and SIGTERM: they set a flag that long work polls (interrupted()) instead of
/// killing the process, so that no partial output or temporary file is left.
void install_interrupt_handler();
bool interrupted();
/// The exit status of a command stopped by a signal: 128 + its number (SIGINT 130, SIGTERM 143).
int interrupt_exit_status();
/// The flag itself, for library calls that take a stop flag (run_montecarlo).
const std::atomic<bool>* interrupt_flag();
/// The readers' options with their stop flag on SIGINT/SIGTERM (every read stops on them).
ReadOptions cli_read_options();
/// Throws Interrupted when a signal came.
void throw_if_interrupted();

/// Refuses, before any work, outputs that are one of the inputs or named twice (empty names
/// skipped).
void check_outputs(const std::vector<std::string>& inputs, const std::vector<std::string>& outputs);
/// Writes the command's outputs all or none (write_files_atomic), unless interrupted;
/// `before_rename` (a store that must commit with them) runs once every file is staged, and a
/// throw from it leaves every target as it was.
void write_outputs(const std::vector<std::pair<std::filesystem::path, std::string>>& files,
                   const std::function<void()>& before_rename = {});
/// Writes an output folder's files all or none; a folder this created is removed again when the
/// writing fails, so that a failed command leaves no partial folder.
void write_out_dir(const std::filesystem::path& dir, const std::vector<std::pair<std::string, std::string>>& named,
                   const std::vector<std::string>& stale = {});

/// True when stderr is a terminal (progress lines are shown only there).
bool stderr_is_terminal();

/// Option checks with one readable line each (CLI11's own ranges print 309-digit limits).
CLI::Validator positive();      ///< a finite number > 0
CLI::Validator non_negative();  ///< a finite number ≥ 0
CLI::Validator at_least(int n); ///< a whole number ≥ n
CLI::Validator iso_date();      ///< a calendar date YYYY-MM-DD

/// Refuses options that change nothing in this run: `given` lists (option, whether given);
/// `why` says why they do nothing (e.g. "with --method paper").
void refuse_unused(const std::vector<std::pair<const char*, bool>>& given, const std::string& why);

/// InputError naming the calibration file when it lacks a triad of the recording.
void require_triads(const Calibration& calibration, const std::string& calibration_path,
                    const std::vector<Triad>& triads, const std::string& recording_path);

/// `MODEL.model.csv` → `MODEL.model-info.json`: the name of an OWSG table's header beside it
/// (the shared layout); empty when `model` does not end in `.model.csv`.
std::string model_info_beside(const std::string& model);
/// The same, only when that file exists (else empty).
std::string existing_model_info_beside(const std::string& model);

/// Registers the procedure-condition options (noise, step errors, tilt, ...) on `app`,
/// bound to `spec` (whose defaults are the paper's conditions).
void add_condition_options(CLI::App& app, SimulationSpec& spec);

}  // namespace hddcal::cli
