// hddcal montecarlo [--runs N] [--preset paper] [conditions] [-o RESULT.json]
#include <fmt/format.h>

#include <csignal>
#include <mutex>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "format.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/simulation/montecarlo.hpp"

namespace hddcal::cli {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_sigint(int) { g_stop.store(true); }

std::string format_result(const MonteCarloResult& r) {
  static const char* ang[] = {"azimuth", "pitch", "roll"};
  std::string out = fmt::format("Monte Carlo: {} of {} runs{}\n", r.runs_completed, r.runs_requested,
                                r.stopped ? " (stopped early)" : "");
  out += fmt::format("{:<6} {:<8} {:>10}", "triad", "angle", "CRB (deg)");
  for (const auto& m : r.methods) out += fmt::format(" {:>11} {:>7} {:>7}", std::string(to_string(m.method)) + " RMS", "ratio", "2σ cov");
  out += "\n";
  for (Eigen::Index k = 0; k < r.crb_deg.rows(); ++k)
    for (int a = 0; a < 3; ++a) {
      out += fmt::format("{:<6} {:<8} {:>10.5f}", r.triads[static_cast<std::size_t>(k)], ang[a], r.crb_deg(k, a));
      for (const auto& m : r.methods)
        out += fmt::format(" {:>11.5f} {:>7.2f} {:>6.1f}%", m.rms_deg(k, a), m.rms_deg(k, a) / r.crb_deg(k, a),
                           100.0 * m.coverage(k, a));
      out += "\n";
    }
  for (const auto& m : r.methods) {
    out += fmt::format("{}: worst-angle RMS {:.5f}°{}\n", to_string(m.method), m.rms_deg.maxCoeff(),
                       m.failures ? fmt::format(", {} runs failed", m.failures) : "");
  }
  return out;
}

}  // namespace

Action add_montecarlo(CLI::App& app) {
  struct Args {
    MonteCarloOptions mc;
    std::string output;
  };
  auto a = std::make_shared<Args>();
  app.add_option("--runs", a->mc.runs, "number of simulated procedures")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--preset", a->mc.preset, "unit: paper, random, aligned")
      ->check(CLI::IsMember({"paper", "random", "aligned"}))
      ->capture_default_str();
  app.add_option("--seed", a->mc.seed, "seed of run 0")->capture_default_str();
  app.add_option("--threads", a->mc.threads, "worker threads")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("-o,--output", a->output, "write the table as JSON");
  add_condition_options(app, a->mc.conditions);
  return [a]() {
    std::signal(SIGINT, on_sigint);
    std::mutex mu;
    const bool tty = stderr_is_terminal();
    auto progress = [&](int done, int total) {
      if (!tty) return;
      std::lock_guard<std::mutex> lock(mu);
      fmt::print(stderr, "\r  {} / {} runs{}", done, total, g_stop ? " (stopping)" : "");
      std::fflush(stderr);
    };
    const MonteCarloResult r = run_montecarlo(a->mc, progress, &g_stop);
    std::signal(SIGINT, SIG_DFL);
    if (tty) fmt::print(stderr, "\n");
    fmt::print("{}", format_result(r));
    if (!a->output.empty()) {
      nlohmann::ordered_json j;
      j["format"] = "hddcal.montecarlo.v1";
      j["runs"] = r.runs_completed;
      j["preset"] = a->mc.preset;
      static const char* ang[] = {"azimuth", "pitch", "roll"};
      for (Eigen::Index k = 0; k < r.crb_deg.rows(); ++k)
        for (int c = 0; c < 3; ++c) {
          auto& e = j["angles"][r.triads[static_cast<std::size_t>(k)]][ang[c]];
          e["crb_deg"] = r.crb_deg(k, c);
          for (const auto& m : r.methods)
            e[to_string(m.method)] = {{"rms_deg", m.rms_deg(k, c)}, {"bias_deg", m.bias_deg(k, c)},
                           {"ratio", m.rms_deg(k, c) / r.crb_deg(k, c)}, {"coverage_2sigma", m.coverage(k, c)}};
        }
      write_file_atomic(a->output, j.dump(2) + "\n");
    }
    return r.stopped ? 130 : 0;
  };
}

}  // namespace hddcal::cli
