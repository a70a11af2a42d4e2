#include "format.hpp"

#include <fmt/chrono.h>
#include <fmt/format.h>

#include <ctime>
#include <unistd.h>

#include "hddcal/core/rotation.hpp"
#include "hddcal/core/version.hpp"

namespace hddcal::cli {

std::string format_calibration_table(const Calibration& cal) {
  std::string out = fmt::format("method {}: misalignment (deg, ±1σ), offset, residual RMS\n", to_string(cal.method));
  out += fmt::format("{:<6} {:>17} {:>17} {:>17}   {:>27}  {:>9}\n", "triad", "azimuth", "pitch",
                     "roll", "offset", "rms");
  for (const auto& t : cal.triads) {
    const auto s = t.sigma_rad();
    out += fmt::format("{:<6}", t.triad.name);
    for (int a = 0; a < 3; ++a)
      out += s ? fmt::format(" {:>9.4f} ±{:<6.4f}", rad2deg(t.angles_rad[a]), rad2deg((*s)[a]))
               : fmt::format(" {:>9.4f} {:<7}", rad2deg(t.angles_rad[a]), "");
    out += fmt::format("   {:>8.2f} {:>8.2f} {:>8.2f} {:<2}  {:>6.3f} {}\n", t.offset[0], t.offset[1],
                       t.offset[2], t.triad.unit(), t.residual_rms, t.triad.unit());
  }
  if (!cal.observability.empty()) {
    std::size_t determined = 0;
    for (const auto& o : cal.observability) determined += o.status == ParameterStatus::Determined;
    out += fmt::format("observability: {} parameters determined (σ in the JSON); fixed:", determined);
    for (const auto& o : cal.observability)
      if (o.status != ParameterStatus::Determined) out += fmt::format("\n  {}: {}", o.label, o.note);
    out += "\n";
  }
  for (const auto& t : cal.triads)
    if (t.scalar_K) {
      const Eigen::Vector3d s = t.sensitivities(), n = t.non_orthogonality_deg();
      out += fmt::format("{:<6} scalar: sensitivity {:.5f} {:.5f} {:.5f}, non-orthogonality xy {:+.3f}° xz {:+.3f}° yz {:+.3f}°\n",
                         t.triad.name, s[0], s[1], s[2], n[0], n[1], n[2]);
    }
  for (const auto& f : cal.flags) out += fmt::format("flag {}: {}\n", f.code, f.message);
  return out;
}

bool stderr_is_terminal() { return isatty(fileno(stderr)) != 0; }

}  // namespace hddcal::cli

namespace hddcal::cli {

void add_condition_options(CLI::App& app, SimulationSpec& s) {
  const char* g = "Procedure conditions";
  app.add_option("--roll-steps", s.roll_steps, "steps of the roll turn")->group(g)->capture_default_str();
  app.add_option("--azimuth-steps", s.azimuth_steps, "steps of the azimuth turn")->group(g)->capture_default_str();
  app.add_option("--acc-noise", s.acc_noise_mg, "accelerometer noise σ per step, mg")->group(g)->capture_default_str();
  app.add_option("--mag-noise", s.mag_noise_nT, "magnetometer noise σ per step, nT")->group(g)->capture_default_str();
  app.add_option("--step-error", s.step_error_deg, "σ of the step angles about nominal, deg")->group(g)->capture_default_str();
  app.add_option("--tilt", s.tilt_deg, "σ of the turntable axis tilt per component, deg")->group(g)->capture_default_str();
  app.add_option("--pointing", s.pointing_nT, "σ of the x field (axis off magnetic West), nT")->group(g)->capture_default_str();
  app.add_option("--gradient", s.gradient_nT, "σ of each magnetometer's own field per component, nT")->group(g)->capture_default_str();
  app.add_option("--drift", s.drift_nT, "σ of a linear field drift over each rotation, nT")->group(g)->capture_default_str();
  app.add_option("--gravity", s.gravity_mg, "nominal gravity, mg")->group(g)->capture_default_str();
  app.add_flag("--blank-angles", s.blank_angles, "leave angle_deg empty")->group(g);
}

std::string generated_line(const std::string& command) {
  return fmt::format("Made by hddcal {} ({}) on {:%Y-%m-%d %H:%M} UTC.", kVersion, command, fmt::gmtime(std::time(nullptr)));
}

}  // namespace hddcal::cli
