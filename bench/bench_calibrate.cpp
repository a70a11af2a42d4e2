// Speed of the calibration on the standard recording: 1 accelerometer + 2 magnetometers,
// 24 + 24 steps (the shared example paper-unit).
#include <benchmark/benchmark.h>

#include <filesystem>

#include "hddcal/io/io.hpp"
#include "estimation/estimators.hpp"
#include "hddcal/estimation/paper_calibrator.hpp"
#include "hddcal/simulation/montecarlo.hpp"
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

// The paper's two turns plus N static shots at random orientations (the general model with
// scalar calibration, covariance included): how the cost grows with the recording.
void BM_CalibrateStatic(benchmark::State& state) {
  hddcal::SimulationSpec spec = hddcal::simulation_preset(hddcal::Preset::Paper, 1);
  spec.static_shots = static_cast<int>(state.range(0));
  const hddcal::Recording rec = hddcal::simulate_procedure(spec).recording;
  for (auto _ : state) benchmark::DoNotOptimize(hddcal::calibrate_ml(rec));
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_CalibrateStatic)->Arg(10)->Arg(250)->Arg(2000)->Arg(10000)->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);

// The cross-validated search for non-linear terms on the scatter + two roll groups
// procedure (2 × 8 roll shots) with N static shots, for a linear unit (range(1) = 0: the
// Legendre search alone) and for one whose accelerometer has P2 and a cross-coupling
// (range(1) = 1: the cross-coupling candidates too). SAP6's recordings have 8 static shots;
// the search runs up to 100 shots in all.
void BM_CalibrateNonlinearSearch(benchmark::State& state) {
  hddcal::SimulationSpec spec = hddcal::simulation_preset(hddcal::Preset::Random, 1);
  spec.gravity_rel_sigma = 0.0;
  spec.step_error_deg = 2.0;
  if (state.range(1) == 1) {
    auto& d = spec.triads[0].nonlinearity;
    for (int axis = 0; axis < 3; ++axis) {
      d[hddcal::nonlinear_index(axis, 2)] = axis == 1 ? -0.003 : 0.003;
      d[hddcal::cross_index(axis)] = axis == 1 ? -0.004 : 0.004;
    }
    spec.triads[0].nonlinearity_cross = 1;
  }
  hddcal::ScatterSpec procedure;
  procedure.static_shots = static_cast<int>(state.range(0));
  const hddcal::Recording rec = hddcal::simulate_scatter_procedure(spec, procedure).recording;
  for (auto _ : state) benchmark::DoNotOptimize(hddcal::calibrate_ml(rec));
  state.SetComplexityN(static_cast<std::int64_t>(rec.steps.size()));
}
BENCHMARK(BM_CalibrateNonlinearSearch)
    ->ArgsProduct({{8, 24, 84, 500, 2000}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

// One run of the Monte Carlo (simulate, Cramér–Rao bound, ml and paper), single-threaded.
void BM_MonteCarloRun(benchmark::State& state) {
  hddcal::MonteCarloOptions o;
  o.runs = 10;
  o.threads = 1;
  for (auto _ : state) benchmark::DoNotOptimize(hddcal::run_montecarlo(o));
  state.SetItemsProcessed(state.iterations() * o.runs);
}
BENCHMARK(BM_MonteCarloRun)->Unit(benchmark::kMillisecond);

void BM_ReadProcedure(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(hddcal::read_procedure(kStandard));
}
BENCHMARK(BM_ReadProcedure)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
