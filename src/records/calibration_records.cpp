#include "hddcal/records/calibration_records.hpp"

#include <fmt/format.h>
#include <openssl/evp.h>
#include <sqlite3.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include "hddcal/core/calendar_date.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/core/parameter_id.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/calibration_json.hpp"

namespace hddcal {
namespace {

/// The database's application id: "HDDC", which tells hddcal's records from another SQLite file.
constexpr int kApplicationId = 0x48444443;
/// How long a store waits for another writer (ms).
constexpr int kBusyTimeoutMs = 30000;

bool is_date(const std::string& d) {
  if (d.size() != 10 || d[4] != '-' || d[7] != '-') return false;
  try {
    parse_iso_date(d);
  } catch (const Error&) {
    return false;
  }
  return true;
}

}  // namespace

// ---- parameters and their comparison ----

std::vector<RecordParameter> record_parameters(const Calibration& c) {
  std::vector<RecordParameter> out;
  for (const TriadCalibration& t : c.triads) {
    const std::string unit = t.triad.kind == TriadKind::Accelerometer ? "mg" : "nT";
    const auto sd = [&](int i) { return t.covariance ? std::sqrt(std::max(0.0, (*t.covariance)(i, i))) : 0.0; };
    for (int i = 0; i < 3; ++i)
      out.push_back({t.triad.name + " " + component_name(Quantity::Misalignment, i), rad2deg(t.angles_rad[i]), rad2deg(sd(i)), "deg"});
    for (int i = 0; i < 3; ++i)
      out.push_back({t.triad.name + " offset " + component_name(Quantity::Offset, i), t.offset[i], sd(3 + i), unit});
    if (t.scalar_K) {
      // The six free entries of the lower-triangular K, row by row.
      static constexpr std::array<std::pair<int, int>, 6> kEntries{{{0, 0}, {1, 0}, {1, 1}, {2, 0}, {2, 1}, {2, 2}}};
      for (int i = 0; i < 6; ++i)
        out.push_back({t.triad.name + " " + component_name(Quantity::Scalar, i), (*t.scalar_K)(kEntries[i].first, kEntries[i].second),
                       t.scalar_sigma ? (*t.scalar_sigma)[i] : 0.0, ""});
    }
  }
  return out;
}

double significance_bound(double alpha, std::size_t n) {
  if (!(alpha > 0 && alpha < 1) || n == 0) throw ArgumentError("significance_bound: α within (0, 1), n ≥ 1");
  // Two-sided: P(|z| > b) = erfc(b / √2) = α / n, solved by bisection (erfc is monotone).
  const double target = alpha / static_cast<double>(n);
  double lo = 0.0, hi = 40.0;
  for (int i = 0; i < 64; ++i) {  // 40 / 2⁶⁴: below a double's resolution
    const double mid = 0.5 * (lo + hi);
    (std::erfc(mid / std::sqrt(2.0)) > target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

CalibrationPair compare_calibrations(const CalibrationRecord& from, const std::vector<RecordParameter>& a,
                                     const CalibrationRecord& to, const std::vector<RecordParameter>& b, double alpha) {
  CalibrationPair p{from, to, {}, {}, 0.0, {}, 0};
  // Made another way: the σ of the difference holds for calibrations made alike.
  const auto differ = [&](const char* what, const std::string& x, const std::string& y) {
    if (!x.empty() && !y.empty() && x != y) p.notes.push_back(fmt::format("{} {} → {}", what, x, y));
  };
  differ("method", from.method, to.method);
  differ("model", from.model, to.model);
  differ("roll reference", from.roll_reference, to.roll_reference);
  if (!from.procedure_sha256.empty() && from.procedure_sha256 == to.procedure_sha256)
    p.notes.push_back("the same procedure (SHA-256) stored twice");
  // Matched by name: in place where both list the same parameters (one unit's calibrations).
  const bool same = a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](const auto& x, const auto& y) {
                      return x.name == y.name;
                    });
  std::map<std::string, const RecordParameter*> by_name;
  if (!same)
    for (const auto& x : a) by_name[x.name] = &x;
  p.changes.reserve(b.size());
  for (std::size_t i = 0; i < b.size(); ++i) {
    const RecordParameter& y = b[i];
    const auto it = same ? by_name.end() : by_name.find(y.name);
    if (!same && it == by_name.end()) continue;
    const RecordParameter& x = same ? a[i] : *it->second;
    ParameterChange c{y.name, y.unit, y.value - x.value, std::hypot(x.sigma, y.sigma), 0.0, false};
    if (x.sigma > 0 && y.sigma > 0) c.z = c.change / c.sigma;
    else c.sigma = 0;  // one of the two has no σ: the change cannot be tested
    p.changes.push_back(c);
  }
  std::size_t tested = 0;
  for (const auto& c : p.changes) tested += c.sigma > 0 ? 1 : 0;  // the bound's n: the parameters with a σ
  p.tested = tested;
  if (tested == 0) return p;
  // One bound per (α, n): a unit's pairs share it.
  thread_local std::map<std::pair<double, std::size_t>, double> bounds;
  const auto key = std::make_pair(alpha, tested);
  auto b_it = bounds.find(key);
  if (b_it == bounds.end()) b_it = bounds.emplace(key, significance_bound(alpha, tested)).first;
  p.z_bound = b_it->second;
  for (auto& c : p.changes)
    if (std::abs(c.z) > p.z_bound) c.significant = true, p.significant.push_back(c);
  std::sort(p.significant.begin(), p.significant.end(),
            [](const ParameterChange& u, const ParameterChange& v) { return std::abs(u.z) > std::abs(v.z); });
  return p;
}

void DiffOptions::validate() const {
  for (const auto* d : {&from_date, &to_date})
    if (*d && !is_date(**d)) throw ArgumentError(fmt::format("a date is YYYY-MM-DD, not '{}'", excerpt(**d)));
  if (from_date && to_date && *from_date > *to_date) throw ArgumentError("--from lies after --to");
  if (!(false_alarm > 0 && false_alarm < 1)) throw ArgumentError("the false-alarm probability lies within (0, 1)");
}

void StoreRequest::validate() const {
  if (normalize_serial(unit).empty() || unit.size() > 200 ||
      std::any_of(unit.begin(), unit.end(), [](char ch) { return static_cast<unsigned char>(ch) < 0x20; }))
    throw ArgumentError("--unit: a serial number of 1–200 printable characters");
  if (!is_date(date)) throw ArgumentError(fmt::format("--date: YYYY-MM-DD, not '{}'", excerpt(date)));
  if (procedure_sha256.size() != 64 || !std::all_of(procedure_sha256.begin(), procedure_sha256.end(), [](char ch) {
        return (ch >= '0' && ch <= '9') || (ch >= 'a' && ch <= 'f');
      }))
    throw ArgumentError("the procedure's SHA-256: 64 lower-case hex digits");
}

std::string normalize_serial(std::string_view serial) {
  const auto space = [](char ch) { return ch == ' ' || ch == '\t'; };
  while (!serial.empty() && space(serial.front())) serial.remove_prefix(1);
  while (!serial.empty() && space(serial.back())) serial.remove_suffix(1);
  std::string out(serial);
  for (char& ch : out)
    if (ch >= 'a' && ch <= 'z') ch = static_cast<char>(ch - 'a' + 'A');
  return out;
}

std::string today_utc() {
  const std::chrono::year_month_day d{std::chrono::floor<std::chrono::days>(std::chrono::system_clock::now())};
  return fmt::format("{:04d}-{:02d}-{:02d}", static_cast<int>(d.year()), static_cast<unsigned>(d.month()),
                     static_cast<unsigned>(d.day()));
}

namespace {
using DigestContext = std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)>;
DigestContext sha256_context() {
  DigestContext ctx(EVP_MD_CTX_new(), EVP_MD_CTX_free);
  if (!ctx || EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1) throw Error("SHA-256: OpenSSL refused to start");
  return ctx;
}
std::string digest_hex(EVP_MD_CTX* ctx) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> md{};
  unsigned int n = 0;
  EVP_DigestFinal_ex(ctx, md.data(), &n);
  std::string hex;
  for (unsigned int i = 0; i < n; ++i) hex += fmt::format("{:02x}", md[i]);
  return hex;
}
}  // namespace

std::string sha256_hex(std::string_view bytes) {
  const DigestContext ctx = sha256_context();
  EVP_DigestUpdate(ctx.get(), bytes.data(), bytes.size());
  return digest_hex(ctx.get());
}

std::string file_sha256(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, 0, "cannot be read");
  const DigestContext ctx = sha256_context();
  std::array<char, 1 << 16> buf{};
  while (in) {
    in.read(buf.data(), buf.size());
    if (in.gcount() > 0) EVP_DigestUpdate(ctx.get(), buf.data(), static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw InputError(path.string(), 0, 0, "cannot be read to its end");
  return digest_hex(ctx.get());
}

// ---- the store ----

/// The connection, and its statements' plumbing: every failure an exception naming the file.
struct CalibrationRecords::Db {
  sqlite3* db = nullptr;
  std::string file;
  int version = 0;  ///< the schema the file has (a reader may open an older one: it never migrates)
  /// One caller at a time: a connection's transactions span several calls (Python releases
  /// the GIL around them; SQLite's own mutex, FULLMUTEX, guards single calls only).
  mutable std::recursive_mutex lock;
  ~Db() {
    if (db) sqlite3_close_v2(db);
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(file, 0, 0, fmt::format("{}: {}", what, db ? excerpt(sqlite3_errmsg(db), 120) : "no connection"));
  }
  void exec(const char* sql) const {
    char* err = nullptr;
    if (sqlite3_exec(db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string msg = err ? err : "";
      sqlite3_free(err);
      throw InputError(file, 0, 0, fmt::format("the records cannot be read or written: {}", excerpt(msg, 120)));
    }
  }
};

namespace {

/// A prepared statement, finalised on scope exit.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& file, const char* sql) : file_(file) {
    if (sqlite3_prepare_v2(db, sql, -1, &s_, nullptr) != SQLITE_OK)
      throw InputError(file, 0, 0, fmt::format("the records cannot be read: {}", excerpt(sqlite3_errmsg(db), 120)));
  }
  ~Statement() { sqlite3_finalize(s_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  Statement& bind(int i, const std::string& v) { return check(sqlite3_bind_text(s_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT)); }
  Statement& bind(int i, double v) { return check(sqlite3_bind_double(s_, i, v)); }
  Statement& bind(int i, std::int64_t v) { return check(sqlite3_bind_int64(s_, i, v)); }
  Statement& bind_null(int i) { return check(sqlite3_bind_null(s_, i)); }
  /// The next row: true while there is one.
  bool step() {
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw InputError(file_, 0, 0, fmt::format("the records cannot be read or written: {}",
                                              excerpt(sqlite3_errmsg(sqlite3_db_handle(s_)), 120)));
  }
  /// A text column: valid UTF-8 (hddcal writes nothing else), or the file is damaged.
  std::string text(int c) const {
    const auto* p = sqlite3_column_text(s_, c);
    std::string t = p ? std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(sqlite3_column_bytes(s_, c)))
                      : std::string();
    if (!is_valid_utf8(t)) throw InputError(file_, 0, 0, "damaged: a text that is not UTF-8; left as it is");
    return t;
  }
  double real(int c) const { return sqlite3_column_double(s_, c); }
  std::int64_t integer(int c) const { return sqlite3_column_int64(s_, c); }
  bool null(int c) const { return sqlite3_column_type(s_, c) == SQLITE_NULL; }
  void reset() {
    sqlite3_reset(s_);
    sqlite3_clear_bindings(s_);
  }

 private:
  Statement& check(int rc) {
    if (rc != SQLITE_OK) throw InputError(file_, 0, 0, "the records cannot be written: a value was refused");
    return *this;
  }
  sqlite3_stmt* s_ = nullptr;
  std::string file_;
};

/// The schema's steps: step v takes a database of user_version v to v + 1.
const std::array<const char*, CalibrationRecords::kSchemaVersion> kMigrations{
    // 0 → 1: the first schema.
    "CREATE TABLE calibrations ("
    " id INTEGER PRIMARY KEY AUTOINCREMENT, unit TEXT NOT NULL, date TEXT NOT NULL,"
    " procedure_sha256 TEXT NOT NULL, temperature_c REAL, method TEXT NOT NULL, flags TEXT NOT NULL,"
    " source TEXT NOT NULL, stored_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now')));"
    "CREATE INDEX calibrations_by_unit ON calibrations (unit, id);"
    // The calibration's JSON apart: the list and the comparison never read its pages.
    "CREATE TABLE calibration_json (record INTEGER PRIMARY KEY REFERENCES calibrations (id), json TEXT NOT NULL);"
    "CREATE TABLE parameters ("
    " record INTEGER NOT NULL REFERENCES calibrations (id), position INTEGER NOT NULL, name TEXT NOT NULL,"
    " value REAL NOT NULL, sigma REAL NOT NULL, unit TEXT NOT NULL, PRIMARY KEY (record, position)) WITHOUT ROWID;",
    // 1 → 2: the procedure model and the roll reference beside the method (a pair made with
    // another is flagged), filled from each record's JSON; the procedures by unit (one stored
    // twice is refused).
    "ALTER TABLE calibrations ADD COLUMN model TEXT NOT NULL DEFAULT '';"
    "ALTER TABLE calibrations ADD COLUMN roll_reference TEXT NOT NULL DEFAULT '';"
    "UPDATE calibrations SET"
    " model = coalesce((SELECT json_extract(json, '$.model') FROM calibration_json WHERE record = id), ''),"
    " roll_reference = coalesce((SELECT json_extract(json, '$.roll_reference') FROM calibration_json WHERE record = id), '');"
    "CREATE INDEX calibrations_by_procedure ON calibrations (unit, procedure_sha256);"};

/// What the file holds before it is written to.
struct Identity {
  int application_id = 0, version = 0;
  std::int64_t objects = 0;  ///< tables, indices, … of any schema
};
Identity identify(const CalibrationRecords::Db& d, bool check) {
  Identity id;
  if (check) {
    Statement s(d.db, d.file, "PRAGMA quick_check");
    const std::string verdict = s.step() ? s.text(0) : "";
    if (verdict != "ok") throw InputError(d.file, 0, 0, fmt::format("a damaged database ({}); left as it is", excerpt(verdict, 60)));
  }
  Statement a(d.db, d.file, "PRAGMA application_id");
  if (a.step()) id.application_id = static_cast<int>(a.integer(0));
  Statement v(d.db, d.file, "PRAGMA user_version");
  if (v.step()) id.version = static_cast<int>(v.integer(0));
  Statement o(d.db, d.file, "SELECT count(*) FROM sqlite_master");
  if (o.step()) id.objects = o.integer(0);
  return id;
}

/// Refuses what is not hddcal's records of a schema this library knows; true for a new file.
bool check_identity(const Identity& id, const std::string& file) {
  if (id.application_id == 0 && id.version == 0 && id.objects == 0) return true;
  if (id.application_id != kApplicationId)
    throw InputError(file, 0, 0, "an SQLite database, but not hddcal's calibration records; left as it is");
  // hddcal writes its application id and the schema version in the transaction that creates
  // the tables: ours with a version below 1 (or tables under version 0) is a damaged header.
  if (id.version < 1)
    throw InputError(file, 0, 0, fmt::format("damaged: hddcal's records with schema version {}; left as it is", id.version));
  if (id.version > CalibrationRecords::kSchemaVersion)
    throw InputError(file, 0, 0, fmt::format("calibration records of schema {}, newer than this hddcal's ({}); left as it is",
                                             id.version, CalibrationRecords::kSchemaVersion));
  return false;
}

/// Refuses a file that is there but not SQLite, without opening it with SQLite.
void check_header(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path.string(), 0, 0, "not a file");
  if (std::filesystem::file_size(path, ec) == 0) return;
  std::ifstream in(path, std::ios::binary);
  std::array<unsigned char, 100> h{};
  in.read(reinterpret_cast<char*>(h.data()), h.size());
  if (in.gcount() < 16 || std::string(reinterpret_cast<const char*>(h.data()), 16) != std::string("SQLite format 3\0", 16))
    throw InputError(path.string(), 0, 0, "not an SQLite database (hddcal's calibration records are one); left as it is");
  // The header's page size (offset 16, 1 for 65536) and page count (28), valid where its change
  // counter (24) equals its version-valid-for (92): a file shorter than that was cut.
  const auto be = [&](int at, int n) {
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) v = v << 8 | h[static_cast<std::size_t>(at + i)];
    return v;
  };
  if (in.gcount() < 100) throw InputError(path.string(), 0, 0, "a truncated SQLite database; left as it is");
  const std::uint64_t page = be(16, 2) == 1 ? 65536 : be(16, 2), pages = be(28, 4);
  if (be(24, 4) == be(92, 4) && pages > 0 && std::filesystem::file_size(path, ec) < page * pages)
    throw InputError(path.string(), 0, 0,
                     fmt::format("a truncated database ({} of its {} pages); left as it is",
                                 std::filesystem::file_size(path, ec) / std::max<std::uint64_t>(page, 1), pages));
}

std::vector<std::string> split_flags(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string f; std::getline(ss, f, ',');)
    if (!f.empty()) out.push_back(f);
  return out;
}

CalibrationRecord record_of(const Statement& s) {
  // Columns: record_columns().
  CalibrationRecord r;
  r.id = s.integer(0), r.unit = s.text(1), r.date = s.text(2), r.procedure_sha256 = s.text(3);
  if (!s.null(4)) r.temperature_c = s.real(4);
  r.method = s.text(5), r.flags = split_flags(s.text(6)), r.source = s.text(7);
  r.model = s.text(8), r.roll_reference = s.text(9);
  return r;
}

/// The record's columns (the model and roll reference '' in a schema-1 file, read as it is).
std::string record_columns(int version) {
  return fmt::format("id, unit, date, procedure_sha256, temperature_c, method, flags, source, {}",
                     version >= 2 ? "model, roll_reference" : "'', ''");
}

/// Opens `path` with `flags`; a reader (read-only) of a file on read-only media, where
/// SQLite cannot make the write-ahead log's index beside it, opens it as immutable instead.
void open_db(CalibrationRecords::Db& d, bool create) {
  const int mutex = SQLITE_OPEN_FULLMUTEX;
  if (create) {
    if (sqlite3_open_v2(d.file.c_str(), &d.db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | mutex, nullptr) != SQLITE_OK)
      d.fail("cannot be opened");
    return;
  }
  if (sqlite3_open_v2(d.file.c_str(), &d.db, SQLITE_OPEN_READONLY | mutex, nullptr) != SQLITE_OK) d.fail("cannot be opened");
  // A first read tells whether the log's index can be had (a read-only folder or medium).
  if (sqlite3_exec(d.db, "SELECT count(*) FROM sqlite_master", nullptr, nullptr, nullptr) == SQLITE_OK) return;
  sqlite3_close_v2(d.db);
  d.db = nullptr;
  char* uri = sqlite3_mprintf("file:%q?immutable=1", std::filesystem::absolute(d.file).string().c_str());
  const int rc = sqlite3_open_v2(uri, &d.db, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI | mutex, nullptr);
  sqlite3_free(uri);
  if (rc != SQLITE_OK) d.fail("cannot be opened");
}

}  // namespace

CalibrationRecords::CalibrationRecords(const std::filesystem::path& path, bool create) : path_(path), db_(std::make_unique<Db>()) {
  db_->file = path.string();
  std::error_code ec;
  if (!create && !std::filesystem::exists(path, ec)) throw InputError(db_->file, 0, 0, "no such calibration records");
  check_header(path);
  open_db(*db_, create);
  sqlite3_busy_timeout(db_->db, kBusyTimeoutMs);
  // Read before anything is written: a file that is not ours is left untouched. The whole file
  // is checked where it is to be written (a read of damaged pages fails where it meets them).
  const Identity found = identify(*db_, create);
  if (check_identity(found, db_->file) && !create) throw InputError(db_->file, 0, 0, "empty: no calibration records");
  db_->version = found.version;
  if (!create) return;  // a reader never writes: an older schema is read as it is
  db_->exec("PRAGMA foreign_keys = ON");
  if (found.version == kSchemaVersion) return;  // already this schema: nothing to write
  db_->exec("PRAGMA journal_mode = WAL");
  // Migrate under the write lock: another process may be creating or migrating the same file.
  db_->exec("BEGIN IMMEDIATE");
  try {
    const Identity id = identify(*db_, false);
    const bool fresh = check_identity(id, db_->file);
    for (int v = fresh ? 0 : id.version; v < kSchemaVersion; ++v) db_->exec(kMigrations[static_cast<std::size_t>(v)]);
    if (fresh || id.version < kSchemaVersion) {
      db_->exec(fmt::format("PRAGMA application_id = {}", kApplicationId).c_str());
      db_->exec(fmt::format("PRAGMA user_version = {}", kSchemaVersion).c_str());
    }
    db_->exec("COMMIT");
    db_->version = kSchemaVersion;
  } catch (...) {
    sqlite3_exec(db_->db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

CalibrationRecords::~CalibrationRecords() = default;

std::int64_t CalibrationRecords::store(const Calibration& c, const StoreRequest& request) {
  request.validate();
  if (db_->version < kSchemaVersion) throw ArgumentError(fmt::format("{}: opened for reading only", db_->file));
  const std::string unit = normalize_serial(request.unit);
  std::string flags;
  for (const auto& f : c.flags) flags += (flags.empty() ? "" : ",") + f.name();
  const std::vector<RecordParameter> params = record_parameters(c);
  const std::string json = calibration_to_json(c);
  const std::lock_guard<std::recursive_mutex> guard(db_->lock);
  db_->exec("BEGIN IMMEDIATE");
  try {
    // One procedure is one calibration: the same recording (byte for byte) stored again would be
    // compared with itself and counted twice in the unit's history.
    Statement dup(db_->db, db_->file, "SELECT id, date FROM calibrations WHERE unit = ? AND procedure_sha256 = ?");
    dup.bind(1, unit).bind(2, request.procedure_sha256);
    if (dup.step())
      throw InconsistentError(fmt::format("{}: this procedure (SHA-256 {}…) is stored already, as record {} of unit {} "
                                          "dated {}; a calibration is stored once",
                                          db_->file, request.procedure_sha256.substr(0, 12), dup.integer(0), unit, dup.text(1)));
    Statement ins(db_->db, db_->file,
                  "INSERT INTO calibrations (unit, date, procedure_sha256, temperature_c, method, flags, source, model,"
                  " roll_reference) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
    ins.bind(1, unit).bind(2, request.date).bind(3, request.procedure_sha256);
    if (c.procedure_temperature_c) ins.bind(4, *c.procedure_temperature_c); else ins.bind_null(4);
    ins.bind(5, std::string(to_string(c.method))).bind(6, flags).bind(7, request.source);
    ins.bind(8, std::string(to_string(c.model))).bind(9, std::string(to_string(c.roll_reference)));
    ins.step();
    const std::int64_t id = sqlite3_last_insert_rowid(db_->db);
    Statement js(db_->db, db_->file, "INSERT INTO calibration_json (record, json) VALUES (?, ?)");
    js.bind(1, id).bind(2, json);
    js.step();
    Statement p(db_->db, db_->file, "INSERT INTO parameters (record, position, name, value, sigma, unit) VALUES (?, ?, ?, ?, ?, ?)");
    for (std::size_t i = 0; i < params.size(); ++i) {
      p.bind(1, id).bind(2, static_cast<std::int64_t>(i)).bind(3, params[i].name).bind(4, params[i].value);
      p.bind(5, params[i].sigma).bind(6, params[i].unit);
      p.step();
      p.reset();
    }
    db_->exec("COMMIT");
    return id;
  } catch (...) {
    sqlite3_exec(db_->db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

namespace {
/// Runs `f` in one read transaction (one snapshot of the file, whatever a writer commits meanwhile).
template <class F>
auto in_read_transaction(const CalibrationRecords::Db& d, F&& f) {
  const std::lock_guard<std::recursive_mutex> guard(d.lock);
  d.exec("BEGIN");
  try {
    auto out = f();
    d.exec("COMMIT");
    return out;
  } catch (...) {
    sqlite3_exec(d.db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}
}  // namespace

std::vector<CalibrationRecord> CalibrationRecords::list(const std::string& unit) const {
  const std::lock_guard<std::recursive_mutex> guard(db_->lock);
  const std::string sql = fmt::format("SELECT {} FROM calibrations{} ORDER BY id", record_columns(db_->version),
                                      unit.empty() ? "" : " WHERE unit = ?");
  Statement s(db_->db, db_->file, sql.c_str());
  if (!unit.empty()) s.bind(1, normalize_serial(unit));
  std::vector<CalibrationRecord> out;
  while (s.step()) out.push_back(record_of(s));
  return out;
}

std::vector<RecordParameter> CalibrationRecords::parameters(std::int64_t id) const {
  const std::lock_guard<std::recursive_mutex> guard(db_->lock);
  Statement s(db_->db, db_->file, "SELECT name, value, sigma, unit FROM parameters WHERE record = ? ORDER BY position");
  s.bind(1, id);
  std::vector<RecordParameter> out;
  while (s.step()) out.push_back({s.text(0), s.real(1), s.real(2), s.text(3)});
  return out;
}

std::string CalibrationRecords::calibration_json(std::int64_t id) const {
  const std::lock_guard<std::recursive_mutex> guard(db_->lock);
  Statement s(db_->db, db_->file, "SELECT json FROM calibration_json WHERE record = ?");
  s.bind(1, id);
  if (!s.step())
    throw InputError(db_->file, 0, 0, fmt::format("no calibration of record {} (a record it does not hold, or a damaged file)", id));
  return s.text(0);
}

CalibrationRecords::History CalibrationRecords::history(const std::string& unit_given) const {
  const std::string unit = normalize_serial(unit_given);
  return in_read_transaction(*db_, [&] {
    History h;
    const std::string sql =
        fmt::format("SELECT {} FROM calibrations WHERE unit = ? ORDER BY date, id", record_columns(db_->version));
    Statement r(db_->db, db_->file, sql.c_str());
    r.bind(1, unit);
    while (r.step()) h.records.push_back(record_of(r));
    std::map<std::int64_t, std::size_t> at;
    for (std::size_t i = 0; i < h.records.size(); ++i) at[h.records[i].id] = i;
    h.parameters.resize(h.records.size());
    Statement s(db_->db, db_->file,
                "SELECT p.record, p.name, p.value, p.sigma, p.unit FROM parameters p JOIN calibrations c ON c.id = p.record"
                " WHERE c.unit = ? ORDER BY p.record, p.position");
    s.bind(1, unit);
    while (s.step()) {
      const auto it = at.find(s.integer(0));
      if (it == at.end()) throw InputError(db_->file, 0, 0, "damaged: a parameter of a record the unit's list does not have");
      h.parameters[it->second].push_back({s.text(1), s.real(2), s.real(3), s.text(4)});
    }
    return h;
  });
}

std::vector<CalibrationPair> CalibrationRecords::diff(const std::string& unit, const DiffOptions& options) const {
  options.validate();
  const History h = history(unit);
  if (h.records.empty()) throw ArgumentError(fmt::format("no calibration of unit '{}' in {}", excerpt(unit), db_->file));
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < h.records.size(); ++i) {
    const std::string& d = h.records[i].date;
    if ((!options.from_date || d >= *options.from_date) && (!options.to_date || d <= *options.to_date)) kept.push_back(i);
  }
  std::vector<CalibrationPair> out;
  out.reserve(kept.size());
  for (std::size_t j = 1; j < kept.size(); ++j)
    out.push_back(compare_calibrations(h.records[kept[j - 1]], h.parameters[kept[j - 1]], h.records[kept[j]],
                                       h.parameters[kept[j]], options.false_alarm));
  return out;
}

}  // namespace hddcal
