// A unit's calibration history (docs/records.md): every calibration of every unit in one SQLite
// database, and what changed between two of them beyond what the calibrations themselves can
// tell apart.
//
// The store: one file (SQLite 3, write-ahead log, a busy timeout, so that several processes
// may store at once), identified by its application id and versioned by its user version,
// migrated on open from the version it has to this one; a file that is not SQLite, or not
// hddcal's records, or of a newer version, or damaged, is refused and never written.
//
// The comparison: per parameter (each triad's misalignment angles, offsets and scale entries)
// the change d = b − a between two calibrations with σ_d = √(σ_a² + σ_b²): two calibrations of
// one unit are independent measurements (their procedures' noise). A change is significant when
// |d| / σ_d exceeds the two-sided bound of a false-alarm probability α over all the parameters
// compared (Bonferroni: per parameter α / n), so that a unit that did not change is called
// changed in about α of its pairs, whatever its number of parameters.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hddcal/core/calibration.hpp"

namespace hddcal {

/// One stored calibration (without its full JSON).
struct CalibrationRecord {
  std::int64_t id = 0;              ///< the record's number, in the order stored
  std::string unit;                 ///< the unit's serial number
  std::string date;                 ///< YYYY-MM-DD: when it was calibrated
  std::string procedure_sha256;     ///< the procedure recording's SHA-256 (hex)
  std::optional<double> temperature_c;  ///< the procedure's mean temperature (°C), where recorded
  std::string method;               ///< ml or paper
  std::vector<std::string> flags;   ///< the calibration's quality flags (codes)
  std::string source;               ///< the procedure's file name, as given
  std::string model;                ///< the procedure model (rotations, general); "" in a schema-1 file
  std::string roll_reference;       ///< housing or table; "" in a schema-1 file
};

/// One parameter of a calibration, as the comparison reads it.
struct RecordParameter {
  std::string name;   ///< e.g. "mag1 pitch", "acc offset y", "mag2 k3"
  double value = 0;   ///< in `unit`
  double sigma = 0;   ///< 1σ in `unit` (0: not known, never significant)
  std::string unit;   ///< deg, mg, nT, or "" (a scale entry)
};

/// Every parameter the comparison reads of a calibration, in a fixed order: per triad its
/// angles (azimuth, pitch, roll; deg), offsets (x, y, z; mg or nT) and, where estimated, its
/// scale entries k0…k5.
std::vector<RecordParameter> record_parameters(const Calibration& calibration);

/// One parameter's change between two calibrations.
struct ParameterChange {
  std::string parameter, unit;
  double change = 0;   ///< b − a
  double sigma = 0;    ///< √(σ_a² + σ_b²)
  double z = 0;        ///< change / sigma (0 without a σ)
  bool significant = false;
};

/// Two consecutive calibrations of a unit compared.
struct CalibrationPair {
  CalibrationRecord from, to;
  std::vector<ParameterChange> changes;      ///< every parameter both have
  std::vector<ParameterChange> significant;  ///< those beyond the bound, largest |z| first
  double z_bound = 0;                        ///< the bound |z| was held against
  /// What differs in how the two were made (method, model, roll reference) or that they are
  /// the same procedure: the σ of the difference holds for calibrations made alike.
  std::vector<std::string> notes;
  /// How many parameters had a σ in both: 0 means the pair cannot be compared.
  std::size_t tested = 0;
};

struct DiffOptions {
  std::optional<std::string> from_date, to_date;  ///< YYYY-MM-DD, inclusive; unset: no bound
  /// The false-alarm probability of a pair (all its parameters together).
  double false_alarm = 0.01;
  /// Throws ArgumentError for a date not YYYY-MM-DD, from after to, α outside (0, 1).
  void validate() const;
};

/// The two-sided bound on |z| for a false-alarm probability `alpha` over `n` parameters.
double significance_bound(double alpha, std::size_t n);

/// The changes between two calibrations' parameters (record_parameters of each; matched by name).
CalibrationPair compare_calibrations(const CalibrationRecord& from, const std::vector<RecordParameter>& a,
                                     const CalibrationRecord& to, const std::vector<RecordParameter>& b, double false_alarm);

/// What to store with a calibration.
struct StoreRequest {
  std::string unit;                ///< serial number; not empty, no control characters (normalize_serial'd when stored)
  std::string date;                ///< YYYY-MM-DD
  std::string procedure_sha256;    ///< 64 hex digits
  std::string source;              ///< the procedure's name, for people
  /// Throws ArgumentError naming what is wrong.
  void validate() const;
};

/// A serial number as the records keep it: surrounding blanks dropped, ASCII letters in upper
/// case ("sn-0042 " and "SN-0042" are one unit).
std::string normalize_serial(std::string_view serial);

/// Today's date in UTC, YYYY-MM-DD: a calibration's date where none is given.
std::string today_utc();

/// The SHA-256 of bytes (hex, lower case): of a procedure as it was read and calibrated.
std::string sha256_hex(std::string_view bytes);
/// The SHA-256 of a file's bytes (hex). Throws InputError for a file that cannot be read.
std::string file_sha256(const std::filesystem::path& path);

class CalibrationRecords {
 public:
  /// The schema this library writes (the database's user_version).
  static constexpr int kSchemaVersion = 2;
  /// Opens the records at `path`: with `create` for writing (created where absent, an older
  /// schema migrated); without, for reading only (read-only media too; an older schema read as
  /// it is, never written). Thread-safe: one connection, its calls one at a time. Throws
  /// InputError naming the file for one that is not SQLite, damaged, not hddcal's records, or
  /// of a newer schema; IoError where it cannot be opened or created. Never writes to a file it
  /// refuses.
  explicit CalibrationRecords(const std::filesystem::path& path, bool create = true);
  ~CalibrationRecords();
  CalibrationRecords(const CalibrationRecords&) = delete;
  CalibrationRecords& operator=(const CalibrationRecords&) = delete;

  /// Stores a calibration (its JSON, its parameters); returns the new record's id. Safe with
  /// other writers on the same file (each store one transaction, waiting up to the busy timeout).
  /// Throws InconsistentError for a procedure (its SHA-256) the unit has stored already,
  /// ArgumentError on records opened for reading.
  std::int64_t store(const Calibration& calibration, const StoreRequest& request);
  /// The records, of one unit or all (empty `unit`), in the order stored.
  std::vector<CalibrationRecord> list(const std::string& unit = {}) const;
  /// A record's parameters (in record_parameters' order) and its calibration JSON.
  std::vector<RecordParameter> parameters(std::int64_t id) const;
  std::string calibration_json(std::int64_t id) const;
  /// A unit's consecutive calibrations (in date order, one date's by id) within the dates
  /// compared. Throws ArgumentError for a
  /// unit with no record.
  std::vector<CalibrationPair> diff(const std::string& unit, const DiffOptions& options) const;
  /// Every parameter of a unit's records in date order (one date's in the order stored), read
  /// in one transaction.
  struct History {
    std::vector<CalibrationRecord> records;
    std::vector<std::vector<RecordParameter>> parameters;  ///< parallel to records
  };
  History history(const std::string& unit) const;
  const std::filesystem::path& path() const { return path_; }
  struct Db;  ///< the connection (opaque)

 private:
  std::filesystem::path path_;
  std::unique_ptr<Db> db_;
};

}  // namespace hddcal
