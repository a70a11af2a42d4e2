// Sample logs (docs/formats.md: "Sensor log" and "Tracking log"): rows of a time (`time_s`) and
// the triads' readings, streamed in constant memory. The one reader of their samples: `segment`
// (procedure/segment.hpp) and the tracking log reader (io/tracking_log.hpp) both read through it;
// and the one writer (SampleLogWriter), which the simulators write through.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hddcal/core/recording.hpp"
#include "hddcal/io/csv_field.hpp"
#include "hddcal/io/plausibility.hpp"

namespace hddcal {

/// A sample log's columns.
struct SampleLogHeader {
  std::size_t line = 0;                   ///< of the header in the file
  std::vector<std::string> names;         ///< every column's name, lower case, in file order
  std::size_t time = 0;                   ///< the index of `time_s`
  std::vector<Triad> triads;              ///< acc, mag1…magN (the readers' unit triads)
  std::vector<std::array<std::size_t, 3>> triad_columns;  ///< per triad, its x, y, z columns' indices
  /// The index of the column `name` (in any case: the names are compared in lower case), where
  /// the log has it.
  std::optional<std::size_t> column(std::string_view name) const;
};

/// One sample, valid only while the callback runs; the callback may take (move) its readings.
struct SampleLogRow {
  const CsvRow& row;                      ///< the row as read (every field, with line and columns)
  double time_s = 0.0;                    ///< s, as read (its order is the caller's to check)
  std::vector<Eigen::Vector3d> readings;  ///< per triad of the header (mg, nT), as read
  std::uint64_t bytes = 0;                ///< of the file read so far (for progress)
};

/// How a sample log is read.
struct SampleLogOptions {
  /// The log's kind, naming it in errors: "a tracking log needs a time_s column (seconds)".
  std::string kind = "a log";
  /// Each reading checked against its sensor's range (implausible_reading), InputError at its
  /// cell; off for a pass that checks the units first (a wrong unit says more than a bad value).
  bool check_readings = true;
  /// The limits and the stop flag (ReadOptions::stop: Interrupted).
  ReadOptions read;
  /// Throws ArgumentError for limits out of range (ReadOptions::validate) or no kind.
  void validate() const;
};

/// Streams the sample log at `path`: `on_header` once, then `on_sample` for each row in file
/// order. Every time and reading must be a number (fast_float; InputError at its cell, naming the
/// column), and with `check_readings` a value its sensor can give. Throws InputError
/// (file:line:column) for a file that is no sample log (no `time_s`, no triads, a line too
/// long, larger than the streamed limit).
void stream_sample_log(const std::filesystem::path& path, const SampleLogOptions& options,
                       const std::function<void(const SampleLogHeader&)>& on_header,
                       const std::function<void(SampleLogRow&)>& on_sample);

/// The writer of sample logs, in the layout stream_sample_log reads: `time_s`, then an optional
/// text column (`label` of a procedure log, `epoch` of a tracking log), the triads' x, y, z, and
/// for a tracking log an optional `coil_state` and the coil's moment `coil_m_n,coil_m_e,coil_m_d`
/// (A·m², north-east-down) and `md_m`. Appends to a string the caller writes out (atomically).
class SampleLogWriter {
 public:
  struct Columns {
    std::vector<std::string> triads;  ///< triad names (acc, mag1, …), in column order
    std::string id;                   ///< "label", "epoch" or empty: the text column after time_s
    bool coil_state = false;          ///< a `coil_state` column (±1)
    bool coil_moment = false;         ///< the coil's moment columns
    bool md = false;                  ///< an `md_m` column: the unit's md (m) while it recorded
    int time_decimals = 4;            ///< s
    int reading_decimals = 4;         ///< mg, nT: the readings' resolution as written
    int moment_decimals = 3;          ///< A·m²
  };
  /// Throws ArgumentError for no triads, a name that is not a column name, an id other than
  /// label/epoch, or decimals outside 0…17.
  explicit SampleLogWriter(Columns columns);
  /// Appends the header line.
  void header(std::string& out) const;
  /// Appends one row: `id` the text column's value (ignored without one), one reading per triad,
  /// `coil_state`, `moment_N` and `md_m` where the columns are there. Throws ArgumentError for
  /// another count of readings.
  void row(std::string& out, double time_s, std::string_view id, const std::vector<Eigen::Vector3d>& readings,
           int coil_state = 0, const Eigen::Vector3d& moment_N = Eigen::Vector3d::Zero(), double md_m = 0.0) const;

 private:
  Columns c_;
};

}  // namespace hddcal
