// Two bores meeting: intersect_bores' cost against the bores' stations and the ranging fixes
// (the ISCWSA MWD Rev5 model on both bores, its declination terms global: shared). Asked: two
// bores of 10,000 stations with 800 ranging fixes ≤ 1 s. B runs alongside A 10 m away; each fix
// pairs one of A's last stations with B's station of the same md, the vector the surveys' own
// plus a centimetre (10 m: within the tracker's reach). Both bores are conditioned by the one
// engine (path_conditioning.hpp), one pass linear in the stations and in the fixes.
#include <benchmark/benchmark.h>

#include "hdd_path.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/navigation/borepath/intersect.hpp"
#include "hddcal/navigation/borepath/path_pipeline.hpp"

namespace {

void BM_Intersect(benchmark::State& state) {
  const std::size_t n = static_cast<std::size_t>(state.range(0)), m = static_cast<std::size_t>(state.range(1));
  const auto a = hddcal::bench::hdd_path(n), b = hddcal::bench::hdd_path(n);
  const hddcal::ErrorModel model = hddcal::builtin_rev5_model();
  const hddcal::SiteReference ref;
  hddcal::IntersectOptions o;
  o.uncertainty_a = o.uncertainty_b = hddcal::options_for(model);
  o.tie_on_a.station = {0.0, hddcal::deg2rad(78.0), hddcal::deg2rad(90.0), "0"};
  // B alongside A, 10 m to its north (ranging along a parallel bore): every fix within the
  // tracker's reach (kMaxTrackingRangeM).
  o.tie_on_b.station = {0.0, hddcal::deg2rad(78.0), hddcal::deg2rad(90.0), "0"};
  o.tie_on_b.position_N = Eigen::Vector3d(10.0, 0.0, 0.0);
  hddcal::BorePathOptions po;
  po.uncertainty = o.uncertainty_a;
  po.uncertainty.per_source = false;
  po.tie_on = o.tie_on_a;
  const auto pa = hddcal::compute_bore_path(a, model, ref, po).survey.position_N;
  po.tie_on = o.tie_on_b;
  const auto pb = hddcal::compute_bore_path(b, model, ref, po).survey.position_N;
  std::vector<hddcal::RangingFix> fixes;
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t k = n - m + i;
    hddcal::RangingFix f;
    f.md_a = a[k].md_m, f.md_b = b[k].md_m;
    f.rel_N = pb[k] - pa[k] + Eigen::Vector3d(0.01, -0.01, 0.005);
    f.rel_covariance_N = Eigen::Vector3d(0.02, 0.02, 0.02).cwiseAbs2().asDiagonal();
    fixes.push_back(f);
  }
  std::size_t passes = 0;
  for (auto _ : state) {
    const hddcal::Intersection x = hddcal::intersect_bores(a, model, b, model, ref, o, fixes);
    passes = x.summary.passes;
    benchmark::DoNotOptimize(x);
  }
  state.counters["passes"] = static_cast<double>(passes);
  state.counters["stations"] = static_cast<double>(2 * n);
  state.counters["fixes"] = static_cast<double>(m);
}
BENCHMARK(BM_Intersect)->Args({1000, 20})->Args({10000, 20})->Args({10000, 200})->Args({10000, 400})->Args({10000, 800})->Unit(benchmark::kMillisecond);

}  // namespace
