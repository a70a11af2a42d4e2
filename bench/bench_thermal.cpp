// Speed of the thermal calibration (goal: 7 temperatures × 20 shots in ≤ 1 s), and how it
// grows with the shots per temperature (×10, ×100: 200 and 2000) and with the temperatures.
// The cost is the degree search: each step tries two degree pairs, each with one fit per
// temperature left out; every fit is linear in the shots.
#include <benchmark/benchmark.h>

#include "hddcal/estimation/calibrate.hpp"
#include "hddcal/estimation/thermal_calibrator.hpp"
#include "hddcal/simulation/thermal_simulation.hpp"

namespace {

struct Case {
  hddcal::SimulatedThermal sim;
  hddcal::Calibration base;
};

Case drifting_unit(int temperatures, int shots) {
  hddcal::ThermalSimSpec spec;
  spec.unit = hddcal::simulation_preset(hddcal::Preset::Random, 5);
  spec.drift = hddcal::thermal_drift_preset(spec.unit, 1.0, 12);
  spec.chamber_c.clear();
  for (int t = 0; t < temperatures; ++t) spec.chamber_c.push_back(-10.0 + 90.0 * t / (temperatures - 1));
  spec.shots_per_temperature = shots;
  spec.stations_per_temperature = 0;
  Case c{hddcal::simulate_thermal(spec), {}};
  c.base = hddcal::calibrate(c.sim.procedure.recording);
  return c;
}

// calibrate_thermal alone (the procedure calibrated once): args temperatures, shots each.
void BM_ThermalCalibration(benchmark::State& state) {
  const Case c = drifting_unit(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  for (auto _ : state)
    benchmark::DoNotOptimize(hddcal::calibrate_thermal(c.base, c.sim.procedure.recording, c.sim.chamber));
  state.SetItemsProcessed(state.iterations() * state.range(0) * state.range(1));
}
BENCHMARK(BM_ThermalCalibration)
    ->Args({7, 20})
    ->Args({7, 200})
    ->Args({7, 2000})
    ->Args({14, 20})
    ->Unit(benchmark::kMillisecond);

}  // namespace
