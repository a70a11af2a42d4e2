// Speed of the tracker: epochs of the shared tracking example (coil 5–40 m), calibrated.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "hddcal/io/io.hpp"
#include "hddcal/estimation/calibrate.hpp"
#include "hddcal/navigation/tracking/tracking.hpp"

namespace {

void BM_TrackEpoch(benchmark::State& state) {
  const std::filesystem::path dir(HDDCAL_TEST_DATA);
  const hddcal::SensorLog log = hddcal::read_sensor_log(dir / "paper-unit.tracking.csv");
  const hddcal::Calibration cal = hddcal::calibrate(hddcal::read_procedure(dir / "paper-unit.procedure.csv"));
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& row = log.rows[i++ % log.rows.size()];
    benchmark::DoNotOptimize(hddcal::locate_coil(log.triads, row.readings, row.coil, *row.coil_moment_N, &cal));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_TrackEpoch);

}  // namespace
