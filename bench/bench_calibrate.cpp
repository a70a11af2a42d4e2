// Speed of the calibration on the standard recording: 1 accelerometer + 2 magnetometers,
// 24 + 24 steps (the shared example paper-unit).
#include <benchmark/benchmark.h>

#include <filesystem>

#include "hddcal/io/io.hpp"
#include "hddcal/estimation/ml_calibrator.hpp"
#include "hddcal/estimation/paper_calibrator.hpp"
#include "hddcal/simulation/simulation.hpp"

namespace {

const std::filesystem::path kStandard = std::filesystem::path(HDDCAL_TEST_DATA) / "paper-unit.procedure.csv";

// One ml solve (both noise passes), without the covariance.
void BM_CalibrateMlSolve(benchmark::State& state) {
  const hddcal::Recording rec = hddcal::read_procedure(kStandard);
  hddcal::MlOptions o;
  o.compute_covariance = false;
  for (auto _ : state) benchmark::DoNotOptimize(hddcal::calibrate_ml(rec, o));
}
BENCHMARK(BM_CalibrateMlSolve)->Unit(benchmark::kMillisecond);

// One ml solve with known noise (a single pass), without the covariance.
void BM_CalibrateMlSinglePass(benchmark::State& state) {
  const hddcal::Recording rec = hddcal::read_procedure(kStandard);
  hddcal::MlOptions o;
  o.compute_covariance = false;
  o.acc_sigma_mg = 0.3;
  o.mag_sigma_nT = 8.0;
  for (auto _ : state) benchmark::DoNotOptimize(hddcal::calibrate_ml(rec, o));
}
BENCHMARK(BM_CalibrateMlSinglePass)->Unit(benchmark::kMillisecond);

// The default: solve, noise estimate, covariance and rank check.
void BM_CalibrateMl(benchmark::State& state) {
  const hddcal::Recording rec = hddcal::read_procedure(kStandard);
  for (auto _ : state) benchmark::DoNotOptimize(hddcal::calibrate_ml(rec));
}
BENCHMARK(BM_CalibrateMl)->Unit(benchmark::kMillisecond);

void BM_CalibratePaper(benchmark::State& state) {
  const hddcal::Recording rec = hddcal::read_procedure(kStandard);
  for (auto _ : state) benchmark::DoNotOptimize(hddcal::calibrate_paper(rec));
}
BENCHMARK(BM_CalibratePaper)->Unit(benchmark::kMillisecond);

// What `hddcal calibrate` does, in process: read, calibrate, write the JSON atomically.
void BM_CalibrateEndToEnd(benchmark::State& state) {
  const auto out = std::filesystem::temp_directory_path() / "hddcal_bench_calibration.json";
  for (auto _ : state) {
    const hddcal::Recording rec = hddcal::read_procedure(kStandard);
    const hddcal::Calibration cal = hddcal::calibrate_ml(rec);
    hddcal::write_file_atomic(out, hddcal::calibration_to_json(cal, &rec));
  }
  std::filesystem::remove(out);
}
BENCHMARK(BM_CalibrateEndToEnd)->Unit(benchmark::kMillisecond);

void BM_ReadProcedure(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(hddcal::read_procedure(kStandard));
}
BENCHMARK(BM_ReadProcedure)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
