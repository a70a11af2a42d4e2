// The calibration records (records/calibration_records.hpp): a round trip through the store;
// an unchanged unit calibrated 20 times is called changed in no more pairs than the false-alarm
// probability allows (the σ of the difference honest); a magnetometer turned 0.2° is named at
// the calibration after the turn; two processes storing at once lose nothing; a truncated, a
// foreign and a newer file are refused and left as they were.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <atomic>
#include <fstream>
#include <functional>
#include <thread>

#include "hddcal/core/errors.hpp"
#include "hddcal/estimation/calibrate.hpp"
#include "hddcal/records/calibration_records.hpp"
#include "hddcal/simulation/simulation.hpp"

namespace hddcal {
namespace {

namespace fs = std::filesystem;

fs::path fresh(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("hddcal_records_" + std::to_string(::getpid()) + "_" + name);
  for (const char* s : {"", "-wal", "-shm", "-journal"}) fs::remove(p.string() + s);
  return p;
}

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// The i-th date of 2026 (28 days a month), and a request for it: each (unit, i) its own
/// procedure (SHA-256), since one procedure is stored once.
StoreRequest request(const std::string& unit, int i) {
  char d[16];
  std::snprintf(d, sizeof d, "2026-%02d-%02d", 1 + (i / 28) % 12, 1 + i % 28);
  char sha[65];
  std::snprintf(sha, sizeof sha, "%016zx%016x%032x", std::hash<std::string>{}(unit), static_cast<unsigned>(i), 0u);
  return StoreRequest{unit, d, sha, "procedure.csv"};
}

/// Runs SQL on a file as another program would.
void sql(const fs::path& db, const char* text) {
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
  char* err = nullptr;
  EXPECT_EQ(sqlite3_exec(h, text, nullptr, nullptr, &err), SQLITE_OK) << (err ? err : "");
  sqlite3_free(err);
  sqlite3_close(h);
}

/// A unit's calibrations: the same unit (its misalignments and offsets drawn from `unit_seed`),
/// each procedure with its own noise, step errors, tilt and pointing; from calibration
/// `turn_at` on mag1 pitched by `turn_deg`.
std::vector<Calibration> calibrations(std::uint64_t unit_seed, int n, int turn_at = -1, double turn_deg = 0.0) {
  const SimulationSpec unit = simulation_preset(Preset::Random, unit_seed);
  std::vector<Calibration> out;
  for (int i = 0; i < n; ++i) {
    SimulationSpec s = unit;
    s.seed = unit_seed * 1000 + static_cast<std::uint64_t>(i) + 1;
    if (turn_at >= 0 && i >= turn_at) turn_triad(s, "mag1", Eigen::Vector3d(0.0, turn_deg, 0.0));
    out.push_back(calibrate(simulate_procedure(s).recording));
  }
  return out;
}

TEST(CalibrationRecords, StoresAndListsWhatItWasGiven) {
  const fs::path db = fresh("roundtrip.sqlite");
  const auto cals = calibrations(3, 2);
  {
    CalibrationRecords r(db);
    EXPECT_EQ(r.store(cals[0], request("SN1", 0)), 1);
    EXPECT_EQ(r.store(cals[1], request("SN2", 1)), 2);
  }
  const CalibrationRecords r(db, false);  // opened again: the schema as written
  const auto all = r.list(), one = r.list("SN2");
  ASSERT_EQ(all.size(), 2u);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].id, 2);
  EXPECT_EQ(one[0].date, "2026-01-02");
  EXPECT_EQ(one[0].procedure_sha256, request("SN2", 1).procedure_sha256);
  EXPECT_EQ(one[0].model, "rotations");
  EXPECT_EQ(one[0].roll_reference, "housing");
  EXPECT_EQ(one[0].method, "ml");
  // The parameters as record_parameters made them: a round trip, to the stored precision.
  const auto want = record_parameters(cals[1]), got = r.parameters(2);
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].name, want[i].name);
    EXPECT_DOUBLE_EQ(got[i].value, want[i].value);
    EXPECT_DOUBLE_EQ(got[i].sigma, want[i].sigma);
  }
  EXPECT_NE(r.calibration_json(1).find("hddcal.calibration.v1"), std::string::npos);
  EXPECT_THROW(r.diff("SN9", {}), ArgumentError);
}

TEST(CalibrationRecords, AnUnchangedUnitIsNotCalledChanged) {
  const fs::path db = fresh("unchanged.sqlite");
  CalibrationRecords r(db);
  int pairs = 0, changed = 0;
  double z2 = 0;
  int nz = 0;
  for (std::uint64_t unit : {21u, 22u, 23u, 24u, 25u}) {
    const std::string sn = "SN" + std::to_string(unit);
    const auto cals = calibrations(unit, 20);
    for (int i = 0; i < 20; ++i) r.store(cals[static_cast<std::size_t>(i)], request(sn, i));
    for (const auto& p : r.diff(sn, {})) {
      ++pairs;
      changed += p.significant.empty() ? 0 : 1;
      for (const auto& c : p.changes)
        if (c.sigma > 0) z2 += c.z * c.z, ++nz;
    }
  }
  const double mean_z2 = z2 / nz;
  std::printf("unchanged: %d of %d pairs called changed; mean z² %.2f over %d changes\n", changed, pairs, mean_z2, nz);
  EXPECT_EQ(pairs, 95);
  EXPECT_GE(pairs - changed, 0.95 * pairs);  // the bound; α = 1 % expects 1 of 95
  // The σ of the difference honest: z² averages 1 (χ²₁), within its spread over ~1,700 changes
  // of consecutive pairs (correlated through the shared calibrations: a generous band).
  EXPECT_GT(mean_z2, 0.7);
  EXPECT_LT(mean_z2, 1.4);
}

TEST(CalibrationRecords, AMagnetometerTurnedIsNamedAtTheCalibrationAfterTheTurn) {
  const fs::path db = fresh("turned.sqlite");
  CalibrationRecords r(db);
  for (std::uint64_t unit : {31u, 32u, 33u, 34u, 35u}) {
    const std::string sn = "SN" + std::to_string(unit);
    const auto cals = calibrations(unit, 20, 10, 0.2);
    for (int i = 0; i < 20; ++i) r.store(cals[static_cast<std::size_t>(i)], request(sn, i));
    const auto pairs = r.diff(sn, {});
    ASSERT_EQ(pairs.size(), 19u);
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      bool named = false;
      for (const auto& c : pairs[k].significant)
        if (c.parameter == "mag1 pitch") {
          named = true;
          if (k == 9) { EXPECT_NEAR(c.change, 0.2, 5 * c.sigma) << sn; }
        }
      // Pair 9 is calibration 10 → 11, the first after the turn.
      EXPECT_EQ(named, k == 9) << sn << " pair " << k;
    }
  }
}

TEST(CalibrationRecords, TwoProcessesStoringAtOnceLoseNothing) {
  const fs::path db = fresh("concurrent.sqlite");
  const Calibration cal = calibrations(5, 1)[0];
  { CalibrationRecords create(db); }
  pid_t child[2];
  for (int w = 0; w < 2; ++w) {
    child[w] = ::fork();
    ASSERT_GE(child[w], 0);
    if (child[w] == 0) {
      int rc = 0;
      try {
        CalibrationRecords r(db);
        for (int i = 0; i < 100; ++i) r.store(cal, request("SN" + std::to_string(w), i));
      } catch (...) {
        rc = 1;
      }
      ::_exit(rc);
    }
  }
  for (pid_t c : child) {
    int status = 0;
    ::waitpid(c, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  const CalibrationRecords r(db, false);
  EXPECT_EQ(r.list().size(), 200u);
  EXPECT_EQ(r.list("SN0").size(), 100u);
  EXPECT_EQ(r.list("SN1").size(), 100u);
}

TEST(CalibrationRecords, ATruncatedForeignOrNewerFileIsRefusedAndLeftAsItWas) {
  // Truncated: the records cut to half their pages.
  const fs::path db = fresh("truncated.sqlite");
  {
    CalibrationRecords r(db);
    const auto cals = calibrations(6, 1);
    for (int i = 0; i < 40; ++i) r.store(cals[0], request("SN6", i));
  }
  fs::resize_file(db, fs::file_size(db) / 2);
  const std::string cut = bytes_of(db);
  EXPECT_THROW(CalibrationRecords{db}, InputError);
  EXPECT_EQ(bytes_of(db), cut);
  // Foreign: an SQLite database of another program; not SQLite at all.
  const fs::path other = fresh("other.sqlite");
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(other.c_str(), &h), SQLITE_OK);
  sqlite3_exec(h, "CREATE TABLE t (x); INSERT INTO t VALUES (1);", nullptr, nullptr, nullptr);
  sqlite3_close(h);
  const std::string before = bytes_of(other);
  try {
    CalibrationRecords r(other);
    ADD_FAILURE() << "a foreign database taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not hddcal's calibration records"), std::string::npos) << e.what();
  }
  EXPECT_EQ(bytes_of(other), before);
  const fs::path text = fresh("text.sqlite");
  std::ofstream(text) << "unit,date\nSN1,2026-01-01\n";
  EXPECT_THROW(CalibrationRecords{text}, InputError);
  EXPECT_EQ(bytes_of(text), "unit,date\nSN1,2026-01-01\n");
  // A damaged header: hddcal's id with a negative schema version, or version 0 with tables
  // (writing opens and reading opens alike; nothing migrated, nothing written).
  for (const char* version : {"-3", "0"}) {
    const fs::path bad = fresh(std::string("version") + version + ".sqlite");
    { CalibrationRecords r(bad); }
    sql(bad, (std::string("PRAGMA user_version = ") + version).c_str());
    const std::string was = bytes_of(bad);
    for (bool create : {true, false}) {
      try {
        CalibrationRecords r(bad, create);
        ADD_FAILURE() << "schema version " << version << " taken";
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("damaged"), std::string::npos) << e.what();
      }
      EXPECT_EQ(bytes_of(bad), was) << version;
    }
  }
  // Newer: records of a schema this library does not know.
  const fs::path newer = fresh("newer.sqlite");
  { CalibrationRecords r(newer); }
  ASSERT_EQ(sqlite3_open(newer.c_str(), &h), SQLITE_OK);
  sqlite3_exec(h, "PRAGMA user_version = 99;", nullptr, nullptr, nullptr);
  sqlite3_close(h);
  EXPECT_THROW(CalibrationRecords{newer}, InputError);
}

TEST(CalibrationRecords, SignificanceBoundIsTheNormalQuantile) {
  // Two-sided normal quantiles (any table): 1.95996 at 5 %, 2.57583 at 1 %; Bonferroni over 10
  // at 1 %: the 0.05 % quantile 3.29053.
  EXPECT_NEAR(significance_bound(0.05, 1), 1.959964, 1e-5);
  EXPECT_NEAR(significance_bound(0.01, 1), 2.575829, 1e-5);
  EXPECT_NEAR(significance_bound(0.01, 10), 3.290527, 1e-5);
}

TEST(CalibrationRecords, ReadersNeverWriteAndAWriterMigratesSchemaOne) {
  // A schema-1 file (as the first release wrote it): the same tables without the model and
  // roll-reference columns and the procedures' index.
  const fs::path db = fresh("schema1.sqlite");
  const auto cals = calibrations(7, 1);
  {
    CalibrationRecords r(db);
    r.store(cals[0], request("SN7", 0));
  }
  sql(db, "DROP INDEX calibrations_by_procedure; ALTER TABLE calibrations DROP COLUMN model;"
          " ALTER TABLE calibrations DROP COLUMN roll_reference; PRAGMA user_version = 1;");
  const std::string was = bytes_of(db);
  {
    const CalibrationRecords reader(db, false);
    const auto list = reader.list("SN7");
    ASSERT_EQ(list.size(), 1u);
    EXPECT_EQ(list[0].model, "");  // schema 1 has no such column: read as it is
    EXPECT_EQ(reader.history("SN7").parameters[0].size(), record_parameters(cals[0]).size());
  }
  EXPECT_EQ(bytes_of(db), was) << "a reader wrote";
  CalibrationRecords writer(db);  // migrated to schema 2: the columns filled from each record's JSON
  EXPECT_EQ(writer.list("SN7")[0].model, "rotations");
  EXPECT_EQ(writer.list("SN7")[0].roll_reference, "housing");
}

TEST(CalibrationRecords, SerialsAreOneUnitWhateverTheirCaseAndAProcedureIsStoredOnce) {
  const fs::path db = fresh("serials.sqlite");
  const auto cals = calibrations(8, 2);
  CalibrationRecords r(db);
  r.store(cals[0], request("sn-0042 ", 0));
  r.store(cals[1], request("SN-0042", 1));
  EXPECT_EQ(r.list("Sn-0042").size(), 2u);
  EXPECT_EQ(r.list()[0].unit, "SN-0042");
  EXPECT_EQ(r.diff("sn-0042", {}).size(), 1u);
  // The same procedure again (its SHA-256), even under another date: refused, nothing stored.
  StoreRequest again = request("SN-0042", 1);
  again.date = "2026-06-01";
  EXPECT_THROW(r.store(cals[1], again), InconsistentError);
  EXPECT_EQ(r.list().size(), 2u);
  StoreRequest blank = request("  ", 2);
  EXPECT_THROW(r.store(cals[1], blank), ArgumentError);
}

TEST(CalibrationRecords, PairsFollowTheDatesAndSayWhatCannotBeCompared) {
  const fs::path db = fresh("dates.sqlite");
  auto cals = calibrations(9, 3);
  CalibrationRecords r(db);
  // Stored out of date order: a record backfilled after a later one.
  r.store(cals[0], request("SN9", 10));  // 2026-01-11
  r.store(cals[1], request("SN9", 20));  // 2026-01-21
  r.store(cals[2], request("SN9", 0));   // 2026-01-01, backfilled
  auto pairs = r.diff("SN9", {});
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0].from.id, 3);
  EXPECT_EQ(pairs[0].to.id, 1);
  EXPECT_EQ(pairs[1].from.id, 1);
  EXPECT_EQ(pairs[1].to.id, 2);
  EXPECT_TRUE(pairs[0].notes.empty());
  EXPECT_GT(pairs[0].tested, 0u);
  // No σ in one of the two: nothing can be tested, and the pair says so (never "no change").
  Calibration bare = cals[2];
  for (auto& t : bare.triads) t.covariance.reset(), t.scalar_sigma.reset();
  bare.method = Method::Paper;
  r.store(bare, request("SN9", 30));
  pairs = r.diff("SN9", {});
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(pairs[2].tested, 0u);
  EXPECT_TRUE(pairs[2].significant.empty());
  ASSERT_EQ(pairs[2].notes.size(), 1u);
  EXPECT_EQ(pairs[2].notes[0], "method ml → paper");
}

TEST(CalibrationRecords, OneConnectionServesThreadsAtOnce) {
  const fs::path db = fresh("threads.sqlite");
  const Calibration cal = calibrations(10, 1)[0];
  CalibrationRecords r(db);
  std::atomic<int> failures{0};
  std::vector<std::thread> threads;
  for (int w = 0; w < 4; ++w)
    threads.emplace_back([&, w] {
      try {
        for (int i = 0; i < 25; ++i) {
          r.store(cal, request("SN" + std::to_string(w), i));
          const auto h = r.history("SN" + std::to_string(w));  // read while the others store
          if (h.records.size() != static_cast<std::size_t>(i + 1) || h.parameters.back().empty()) ++failures;
        }
      } catch (...) {
        ++failures;
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_EQ(r.list().size(), 100u);
}

}  // namespace
}  // namespace hddcal
