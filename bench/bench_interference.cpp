// The interference estimate's cost against the run's length: a 1 km crossing of n stations
// (the usual ~105 at 9.6 m; 10× and 100× that) with two poles and cross-axial fields, two
// magnetometers, mode auto. Each station's orientation is its own block, eliminated by Schur:
// time and memory linear in n. The goal is ≤ 1 s at 10 000 stations. BM_SurveyRun adds the
// per-station survey and its σ (noise and the estimate's covariance propagated).
#include <benchmark/benchmark.h>

#include "hddcal/core/rotation.hpp"
#include "hddcal/io/sensor_log.hpp"
#include "hddcal/navigation/survey/interference.hpp"
#include "hddcal/navigation/survey/survey_pipeline.hpp"
#include "hddcal/simulation/bore_simulation.hpp"

namespace {

struct Run {
  hddcal::SensorLog log;
  std::vector<std::vector<Eigen::Vector3d>> readings;
  hddcal::BhaGeometry bha;
};

Run crossing(std::size_t n) {
  hddcal::BoreSpec s;
  s.heading_deg = 315.0;
  s.spacing_m = hddcal::bore_design_length(s) / static_cast<double>(n);
  s.bha = hddcal::BhaGeometry{{"mag1", "mag2"}, {0.5, -0.5}, 2.0, -2.5};
  s.poles_nT_m2 = {1200.0, -900.0};
  s.cross_axial_nT = {Eigen::Vector2d(20.0, -30.0), Eigen::Vector2d(15.0, 10.0)};
  Run r;
  r.bha = *s.bha;
  r.log = hddcal::parse_sensor_log(hddcal::simulate_bore(hddcal::simulation_preset(hddcal::Preset::Aligned, 1), s).stations_csv, "bore");
  for (const auto& row : r.log.rows) r.readings.push_back(row.readings);
  return r;
}

hddcal::InterferenceOptions options(const Run& r) {
  hddcal::InterferenceOptions o;
  o.bha = r.bha;
  o.acc_sigma_mg = 0.3, o.mag_sigma_nT = 10.0;
  return o;
}

const hddcal::ReferencePrior kReference{50000.0, hddcal::deg2rad(65.0), 138.0, hddcal::deg2rad(0.2)};

void BM_InterferenceEstimate(benchmark::State& state) {
  const Run r = crossing(static_cast<std::size_t>(state.range(0)));
  const hddcal::InterferenceOptions o = options(r);
  int iterations = 0;
  for (auto _ : state) iterations = hddcal::estimate_interference(r.log.triads, r.readings, kReference, o).iterations;
  state.counters["iterations"] = iterations;
  state.SetComplexityN(state.range(0));
  state.counters["stations"] = static_cast<double>(r.readings.size());
}
BENCHMARK(BM_InterferenceEstimate)->Arg(105)->Arg(1050)->Arg(10500)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oN);

void BM_SurveyRun(benchmark::State& state) {
  const Run r = crossing(static_cast<std::size_t>(state.range(0)));
  hddcal::SurveyRunOptions o;
  o.interference = options(r);
  o.survey.reference_field_nT = kReference.field_nT, o.survey.reference_dip_deg = 65.0;
  o.acc_sigma_mg = 0.3, o.mag_sigma_nT = 10.0;
  for (auto _ : state) benchmark::DoNotOptimize(hddcal::survey_run(r.log, nullptr, o));
  state.SetComplexityN(state.range(0));
  state.counters["stations"] = static_cast<double>(r.readings.size());
}
BENCHMARK(BM_SurveyRun)->Arg(105)->Arg(1050)->Arg(10500)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oN);

}  // namespace
