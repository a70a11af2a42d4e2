#include "hddcal/simulation/montecarlo.hpp"

#include <mutex>
#include <optional>
#include <thread>

#include "hddcal/core/errors.hpp"
#include "hddcal/estimation/calibrate.hpp"
#include "hddcal/core/rotation.hpp"

namespace hddcal {
namespace {

/// The estimator's parameter layout of a simulated truth, for the Cramér–Rao bound.
MlParameters ml_parameters(const SimulatedParameters& t) {
  MlParameters p;
  p.angles = t.angles;
  p.offsets = t.offsets;
  p.fields = t.fields;
  p.roll = t.roll;
  p.azimuth = t.azimuth;
  p.tilt = t.tilt;
  return p;
}

struct RunResult {
  bool done = false;
  Eigen::MatrixXd crb_var;  // rad²
  std::vector<std::optional<Eigen::MatrixXd>> error, sigma;  // per method, rad
};

}  // namespace

MonteCarloResult run_montecarlo(const MonteCarloOptions& options,
                                const std::function<void(int, int)>& progress,
                                const std::atomic<bool>* stop) {
  if (options.runs < 1) throw ArgumentError("montecarlo: runs must be at least 1");
  const std::size_t nm = options.methods.size();
  std::vector<RunResult> results(static_cast<std::size_t>(options.runs));
  std::atomic<int> next{0}, done{0};

  auto work = [&]() {
    while (!(stop && stop->load())) {
      const int i = next.fetch_add(1);
      if (i >= options.runs) break;
      SimulationSpec spec = options.conditions;
      const std::uint64_t seed = options.seed + static_cast<std::uint64_t>(i);
      spec.triads = simulation_preset(options.preset, seed).triads;
      spec.seed = seed;
      const Simulation sim = simulate_procedure(spec);
      const std::size_t nt = sim.recording.triads.size();
      RunResult r;
      std::vector<double> sigma;
      for (const auto& t : sim.recording.triads)
        sigma.push_back(t.kind == TriadKind::Accelerometer ? spec.acc_noise_mg : spec.mag_noise_nT);
      const Eigen::MatrixXd crb = cramer_rao_angles(sim.recording, ml_parameters(sim.truth.parameters), sigma);
      r.crb_var.resize(static_cast<Eigen::Index>(nt), 3);
      for (std::size_t k = 0; k < nt; ++k)
        for (int a = 0; a < 3; ++a) r.crb_var(k, a) = crb(3 * k + a, 3 * k + a);
      for (const Method m : options.methods) {
        try {
          CalibrationOptions co;
          co.method = m;
          const Calibration cal = calibrate(sim.recording, co);
          Eigen::MatrixXd err(nt, 3), sig(nt, 3);
          for (std::size_t k = 0; k < nt; ++k) {
            const auto& t = cal.triads[k];
            for (int a = 0; a < 3; ++a) err(k, a) = wrap_pi(t.angles_rad[a] - sim.truth.parameters.angles[k][a]);
            sig.row(k) = t.sigma_rad().value().transpose();
          }
          r.error.emplace_back(err);
          r.sigma.emplace_back(sig);
        } catch (const Error&) {
          r.error.emplace_back(std::nullopt);
          r.sigma.emplace_back(std::nullopt);
        }
      }
      r.done = true;
      results[static_cast<std::size_t>(i)] = std::move(r);
      const int d = done.fetch_add(1) + 1;
      if (progress) progress(d, options.runs);
    }
  };
  std::vector<std::thread> pool;
  const int nthreads = std::max(1, options.threads);
  for (int t = 1; t < nthreads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();

  MonteCarloResult out;
  out.runs_requested = options.runs;
  Eigen::Index nt = 0;
  for (const auto& r : results)
    if (r.done) {
      nt = r.crb_var.rows();
      break;
    }
  out.crb_deg = Eigen::MatrixXd::Zero(nt, 3);
  for (const auto& t : simulation_preset(options.preset, options.seed).triads) out.triads.push_back(t.name);
  std::vector<Eigen::MatrixXd> sq(nm, Eigen::MatrixXd::Zero(nt, 3)), sum(nm, Eigen::MatrixXd::Zero(nt, 3)),
      cover(nm, Eigen::MatrixXd::Zero(nt, 3));
  std::vector<int> ok(nm, 0), fail(nm, 0);
  for (const auto& r : results) {
    if (!r.done) continue;
    ++out.runs_completed;
    out.crb_deg += r.crb_var;
    for (std::size_t m = 0; m < nm; ++m) {
      if (!r.error[m]) {
        ++fail[m];
        continue;
      }
      ++ok[m];
      const auto& e = *r.error[m];
      sq[m] += e.cwiseAbs2();
      sum[m] += e;
      cover[m] += (e.cwiseAbs().array() <= 2.0 * r.sigma[m]->array()).cast<double>().matrix();
    }
  }
  out.stopped = out.runs_completed < options.runs;
  const double d = rad2deg(1.0);
  if (out.runs_completed > 0) out.crb_deg = (out.crb_deg / out.runs_completed).cwiseSqrt() * d;
  for (std::size_t m = 0; m < nm; ++m) {
    MethodStats s;
    s.method = options.methods[m];
    s.failures = fail[m];
    const double n = std::max(1, ok[m]);
    s.rms_deg = (sq[m] / n).cwiseSqrt() * d;
    s.bias_deg = sum[m] / n * d;
    s.coverage = cover[m] / n;
    out.methods.push_back(s);
  }
  return out;
}

}  // namespace hddcal
