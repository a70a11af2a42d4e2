#include "format.hpp"

#include <fmt/chrono.h>
#include <fmt/format.h>

#include <algorithm>

#include <csignal>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <optional>
#include <unistd.h>

#include "hddcal/core/calendar_date.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/atomic_output.hpp"
#include "hddcal/core/version.hpp"

namespace hddcal::cli {

namespace {

/// The thermal terms: per triad the degrees and the linear drifts with their σ, then the notes.
std::string format_thermal(const Calibration& cal) {
  if (!cal.thermal) return "";
  const ThermalCalibration& th = *cal.thermal;
  std::string out = fmt::format("thermal: T_ref {:.1f} °C, {} temperatures over {:.1f} … {:.1f} °C\n", th.reference_c,
                                th.temperatures, th.min_c, th.max_c);
  for (const auto& t : cal.triads) {
    if (!t.thermal) {
      out += fmt::format("  {:<6} no drift (no term lowers the held-out residual)\n", t.triad.name);
      continue;
    }
    out += fmt::format("  {:<6} offset degree {}, sensitivity degree {}; per °C:", t.triad.name, t.thermal->offset_degree,
                       t.thermal->sensitivity_degree);
    for (const auto& x : th.terms)
      if (x.triad == t.triad.name && x.degree == 1)
        out += x.quantity == "offset" ? fmt::format(" o{} {:+.4g}±{:.2g} {}", "xyz"[x.axis], x.value, x.sigma, t.triad.unit())
                                      : fmt::format(" k{} {:+.1f}±{:.1f} ppm", "xyz"[x.axis], 1e6 * x.value, 1e6 * x.sigma);
    out += "\n";
  }
  for (const auto& n : th.notes) out += fmt::format("  note: {}\n", n);
  return out;
}

}  // namespace

std::string format_calibration_table(const Calibration& cal) {
  std::string out = fmt::format("method {}: misalignment (deg, ±1σ), offset, residual RMS\n", to_string(cal.method));
  out += fmt::format("{:<6} {:>17} {:>17} {:>17}   {:>27}  {:>9}\n", "triad", "azimuth", "pitch",
                     "roll", "offset", "rms");
  for (std::size_t k = 0; k < cal.triads.size(); ++k) {
    const auto& t = cal.triads[k];
    const auto s = t.sigma_rad();
    out += fmt::format("{:<6}", t.triad.name);
    for (int a = 0; a < 3; ++a) {
      // An angle held by a gauge choice has no σ: it reads "fixed", not "±0.0000".
      const bool fixed = std::any_of(cal.observability.begin(), cal.observability.end(), [&](const ObservabilityItem& o) {
        return o.status == ParameterStatus::Fixed &&
               o.parameter == ParameterId{Quantity::Misalignment, static_cast<int>(k), a};
      });
      out += fixed ? fmt::format(" {:>9.4f} {:<7}", rad2deg(t.angles_rad[a]), "fixed")
             : s   ? fmt::format(" {:>9.4f} ±{:<6.4f}", rad2deg(t.angles_rad[a]), rad2deg((*s)[a]))
                   : fmt::format(" {:>9.4f} {:<7}", rad2deg(t.angles_rad[a]), "");
    }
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
  // The non-linear terms chosen change the firmware header's layout (export --format c).
  std::string nonlinear;
  for (const auto& t : cal.triads)
    if (t.nonlinearity) nonlinear += fmt::format("{}{}={}", nonlinear.empty() ? "" : ", ", t.triad.name, to_string(t.nonlinearity->shape));
  out += nonlinear.empty() ? "non-linear terms: none (every triad linear)\n"
                           : fmt::format("non-linear terms: {} (they change the firmware header: export it again)\n", nonlinear);
  out += format_thermal(cal);
  for (const auto& f : cal.flags) out += fmt::format("flag {}: {}\n", f.name(), f.message);
  return out;
}

bool stderr_is_terminal() { return isatty(fileno(stderr)) != 0; }

namespace {
std::atomic<bool> g_signal{false};  // lock-free: safe to set from a signal handler
std::atomic<int> g_signal_number{0};
extern "C" void on_signal(int number) {
  g_signal_number.store(number);
  g_signal.store(true);
}
}  // namespace

void install_interrupt_handler() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool interrupted() { return g_signal.load(); }
int interrupt_exit_status() { return 128 + (g_signal_number.load() ? g_signal_number.load() : SIGINT); }
const std::atomic<bool>* interrupt_flag() { return &g_signal; }


ReadOptions cli_read_options() {
  ReadOptions o;
  o.stop = &g_signal;
  return o;
}

void throw_if_interrupted() {
  if (interrupted()) throw Interrupted();
}

void check_outputs(const std::vector<std::string>& inputs, const std::vector<std::string>& outputs) {
  std::vector<std::filesystem::path> in, out;
  for (const auto& i : inputs)
    if (!i.empty()) in.emplace_back(i);
  for (const auto& o : outputs)
    if (!o.empty()) out.emplace_back(o);
  check_distinct_paths(in, out);
}

void write_outputs(const std::vector<std::pair<std::filesystem::path, std::string>>& files,
                   const std::function<void()>& before_rename) {
  throw_if_interrupted();
  write_files_atomic(files, [&] {
    if (interrupted()) return false;
    if (before_rename) before_rename();
    return true;
  });
}

}  // namespace hddcal::cli

namespace hddcal::cli {

namespace {
std::optional<double> number_of(const std::string& text) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}
std::string shown(const std::string& text) { return text.size() > 40 ? text.substr(0, 40) + "…" : text; }
}  // namespace

CLI::Validator positive() {
  return CLI::Validator(
      [](std::string& t) {
        const auto v = number_of(t);
        return v && *v > 0 ? std::string() : "must be a positive number, found '" + shown(t) + "'";
      },
      "POSITIVE");
}

CLI::Validator non_negative() {
  return CLI::Validator(
      [](std::string& t) {
        const auto v = number_of(t);
        return v && *v >= 0 ? std::string() : "must be a number ≥ 0, found '" + shown(t) + "'";
      },
      "≥0");
}

CLI::Validator at_least(int n) {
  return CLI::Validator(
      [n](std::string& t) {
        const auto v = number_of(t);
        return v && *v >= n && *v == std::floor(*v) && *v < 1e9 ? std::string()
                                                                : fmt::format("must be a whole number ≥ {}, found '{}'", n, shown(t));
      },
      fmt::format("INT≥{}", n));
}

CLI::Validator iso_date() {
  return CLI::Validator(
      [](std::string& t) {
        try {
          parse_iso_date(t);
          return std::string();
        } catch (const ArgumentError&) {
          return "must be a date YYYY-MM-DD, found '" + shown(t) + "'";
        }
      },
      "YYYY-MM-DD");
}

void refuse_unused(const std::vector<std::pair<const char*, bool>>& given, const std::string& why) {
  for (const auto& [name, was_given] : given)
    if (was_given) throw ArgumentError(fmt::format("{} does nothing {}", name, why));
}

std::string model_info_beside(const std::string& model) {
  const std::string suffix = ".model.csv";
  if (model.size() <= suffix.size() || model.compare(model.size() - suffix.size(), suffix.size(), suffix) != 0) return {};
  return model.substr(0, model.size() - suffix.size()) + ".model-info.json";
}

std::string existing_model_info_beside(const std::string& model) {
  const std::string info = model_info_beside(model);
  std::error_code ec;
  return !info.empty() && std::filesystem::is_regular_file(info, ec) ? info : std::string();
}

void require_triads(const Calibration& cal, const std::string& cal_path, const std::vector<Triad>& triads,
                    const std::string& recording_path) {
  for (const auto& t : triads) {
    const TriadCalibration* c = cal.find(t.name);
    if (!c) throw InputError(cal_path, 0, 0, fmt::format("has no triad '{}', which {} has", t.name, recording_path));
    if (c->triad.kind != t.kind)
      throw InputError(cal_path, 0, 0, fmt::format("triad '{}' is in {} here, in {} in {}", t.name, c->triad.unit(),
                                                   t.unit(), recording_path));
  }
}

void add_condition_options(CLI::App& app, SimulationSpec& s) {
  const char* g = "Procedure conditions";
  app.add_option("--roll-steps", s.roll_steps, "steps of the roll turn")->group(g)->capture_default_str()->check(at_least(1));
  app.add_option("--azimuth-steps", s.azimuth_steps, "steps of the azimuth turn")->group(g)->capture_default_str()->check(at_least(1));
  app.add_option("--acc-noise", s.acc_noise_mg, "accelerometer noise σ per step, mg")->group(g)->capture_default_str()->check(non_negative());
  app.add_option("--mag-noise", s.mag_noise_nT, "magnetometer noise σ per step, nT")->group(g)->capture_default_str()->check(non_negative());
  app.add_option("--step-error", s.step_error_deg, "σ of the step angles about nominal, deg")->group(g)->capture_default_str()->check(non_negative());
  app.add_option("--tilt", s.tilt_deg, "σ of the turntable axis tilt per component, deg")->group(g)->capture_default_str()->check(non_negative());
  app.add_option("--pointing", s.pointing_nT, "σ of the x field (axis off magnetic West), nT")->group(g)->capture_default_str()->check(non_negative());
  app.add_option("--gradient", s.gradient_nT, "σ of each magnetometer's own field per component, nT")->group(g)->capture_default_str()->check(non_negative());
  app.add_option("--drift", s.drift_nT, "σ of a linear field drift over each rotation, nT")->group(g)->capture_default_str()->check(non_negative());
  app.add_option("--gravity", s.gravity_mg, "nominal gravity, mg")->group(g)->capture_default_str()->check(positive());
  app.add_flag("--blank-angles", s.blank_angles, "leave angle_deg empty")->group(g);
  app.add_option("--static-shots", s.static_shots, "static shots at random orientations after the turns")
      ->group(g)->capture_default_str()->check(at_least(0));
}

std::string generated_line(const std::string& command) {
  return fmt::format("Made by hddcal {} ({}) on {:%Y-%m-%d %H:%M} UTC.", kVersion, command, fmt::gmtime(std::time(nullptr)));
}

void write_out_dir(const std::filesystem::path& dir, const std::vector<std::pair<std::string, std::string>>& named,
                   const std::vector<std::string>& stale) {
  throw_if_interrupted();
  hddcal::write_out_dir(dir, named, stale, [] { return !interrupted(); });
}


}  // namespace hddcal::cli
