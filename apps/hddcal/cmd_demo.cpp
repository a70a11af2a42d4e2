// hddcal demo: simulate the paper's unit, calibrate it, print the result beside Table 1.
#include <fmt/format.h>

#include "commands.hpp"
#include "format.hpp"
#include "hddcal/ml_calibrator.hpp"
#include "hddcal/paper_calibrator.hpp"
#include "hddcal/rotation.hpp"
#include "hddcal/simulation.hpp"

namespace hddcal::cli {

Action add_demo(CLI::App& app) {
  auto seed = std::make_shared<std::uint64_t>(1);
  app.add_option("--seed", *seed, "random seed of the simulated procedure")->capture_default_str();
  return [seed]() {
    SimulationSpec spec = simulation_preset("paper", *seed);
    spec.seed = *seed;
    const Simulation sim = simulate_procedure(spec);
    fmt::print("Simulated the paper's unit (Zikmund & Včelák, Table 1): 1 accelerometer, 2 "
               "magnetometers;\n{} + {} steps, noise {} mg / {} nT, step errors σ {}°, tilt σ {}°, "
               "pointing σ {} nT, gradient σ {} nT.\n\n",
               spec.roll_steps, spec.azimuth_steps, spec.acc_noise_mg, spec.mag_noise_nT,
               spec.step_error_deg, spec.tilt_deg, spec.pointing_nT, spec.gradient_nT);
    const Calibration ml = calibrate_ml(sim.recording);
    const Calibration paper = calibrate_paper(sim.recording);
    static const char* ang[] = {"azimuth", "pitch", "roll"};
    fmt::print("{:<6} {:<8} {:>9} {:>19} {:>10}\n", "triad", "angle", "Table 1", "ml (±1σ)", "paper");
    for (std::size_t k = 0; k < ml.triads.size(); ++k)
      for (int a = 0; a < 3; ++a)
        fmt::print("{:<6} {:<8} {:>9.2f} {:>10.4f} ±{:<7.4f} {:>10.4f}\n", ml.triads[k].triad.name, ang[a],
                   spec.triads[k].misalignment_deg[a], rad2deg(ml.triads[k].angles_rad[a]),
                   rad2deg(ml.triads[k].sigma_rad()[a]), rad2deg(paper.triads[k].angles_rad[a]));
    double worst_ml = 0, worst_paper = 0;
    for (std::size_t k = 0; k < ml.triads.size(); ++k)
      for (int a = 0; a < 3; ++a) {
        worst_ml = std::max(worst_ml, std::abs(rad2deg(ml.triads[k].angles_rad[a]) - spec.triads[k].misalignment_deg[a]));
        worst_paper = std::max(worst_paper, std::abs(rad2deg(paper.triads[k].angles_rad[a]) - spec.triads[k].misalignment_deg[a]));
      }
    fmt::print("\nlargest angle error: ml {:.4f}°, paper {:.4f}°\n", worst_ml, worst_paper);
    return 0;
  };
}

}  // namespace hddcal::cli
