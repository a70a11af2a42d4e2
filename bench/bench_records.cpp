// Calibration records: `list` and `diff` against the records' number. Asked: 10,000 records,
// list and diff in ≤ 100 ms. The records: 10,000 calibrations of 100 units (100 each), and of one
// unit alone (the worst diff: 9,999 pairs). Each store is one transaction; the setup's stores are
// not measured.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "hddcal/estimation/calibrate.hpp"
#include "hddcal/records/calibration_records.hpp"
#include "hddcal/simulation/simulation.hpp"

namespace {

namespace fs = std::filesystem;

/// A records file of `n` calibrations over `units` units, built once per process.
const fs::path& records_of(int n, int units) {
  static std::map<std::pair<int, int>, fs::path> made;
  auto& p = made[{n, units}];
  if (!p.empty()) return p;
  p = fs::temp_directory_path() / ("hddcal_bench_records_" + std::to_string(::getpid()) + "_" + std::to_string(n) + "_" +
                                   std::to_string(units) + ".sqlite");
  const hddcal::Calibration cal = hddcal::calibrate(hddcal::simulate_procedure(hddcal::simulation_preset(hddcal::Preset::Random, 3)).recording);
  hddcal::CalibrationRecords r(p);
  for (int i = 0; i < n; ++i) {
    char d[16];
    std::snprintf(d, sizeof d, "20%02d-%02d-%02d", 10 + (i / units) / 336 % 80, 1 + (i / units) / 28 % 12, 1 + (i / units) % 28);
    r.store(cal, {"SN" + std::to_string(i % units), d, std::string(64, 'a'), "procedure.csv"});
  }
  return p;
}

void BM_RecordsList(benchmark::State& state) {
  const fs::path& p = records_of(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  for (auto _ : state) {
    const hddcal::CalibrationRecords r(p, false);
    benchmark::DoNotOptimize(r.list());
  }
  state.counters["records"] = static_cast<double>(state.range(0));
}

void BM_RecordsDiff(benchmark::State& state) {
  const fs::path& p = records_of(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  for (auto _ : state) {
    const hddcal::CalibrationRecords r(p, false);
    benchmark::DoNotOptimize(r.diff("SN0", {}));
  }
  state.counters["records"] = static_cast<double>(state.range(0));
  state.counters["per_unit"] = static_cast<double>(state.range(0) / state.range(1));
}

}  // namespace

BENCHMARK(BM_RecordsList)->Args({100, 1})->Args({1000, 10})->Args({10000, 100})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RecordsDiff)->Args({1000, 10})->Args({10000, 100})->Args({10000, 1})->Unit(benchmark::kMillisecond);
