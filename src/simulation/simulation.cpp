// The procedure simulator. Deliberately written without the estimators' rotation helpers:
// every rotation here is an Eigen::AngleAxis (active), transposed where a passive one is meant.
#include "hddcal/simulation/simulation.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <cmath>
#include <random>

#include "hddcal/core/errors.hpp"
#include "hddcal/io/sample_log.hpp"
#include "hddcal/io/tracking_truth.hpp"
#include "hddcal/core/paper_table1.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/simulation/random.hpp"
#include "simulation/sim_frames.hpp"

namespace hddcal {
namespace {

// Coordinates of a fixed vector in a frame turned (actively) by `angle` about `axis`.
Eigen::Matrix3d passive(double angle, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix().transpose();
}

using detail::sensor_from_housing;

/// Three draws of `normal` (σ → one N(0, σ²) draw), the last component first: the order gcc gave
/// `Eigen::Vector3d(normal(σ), normal(σ), normal(σ))`, whose order C++ leaves to the compiler
/// (simulation/random.hpp), so that the seeds recorded with gcc keep their samples under clang.
template <class Normal>
Eigen::Vector3d normal_vector(Normal& normal, double sigma) {
  Eigen::Vector3d v;
  for (int i = 2; i >= 0; --i) v[i] = normal(sigma);
  return v;
}

/// The spec's static shots: orientations uniform over all rotations, group "scatter".
void add_static_shots(const SimulationSpec& spec, const std::vector<Eigen::Matrix3d>& C,
                      const std::vector<Eigen::Vector3d>& field, std::mt19937_64& rng, Recording& rec) {
  std::normal_distribution<double> N01(0.0, 1.0);
  auto normal = [&](double sigma) { return sigma * N01(rng); };
  for (int s = 0; s < spec.static_shots; ++s) {
    const Eigen::Quaterniond q(draw_vector<4>(N01, rng).normalized());
    const Eigen::Matrix3d H_W = q.toRotationMatrix();
    Step step;
    step.rotation = StepKind::Static;
    step.group = "scatter";
    step.index = s;
    for (std::size_t k = 0; k < spec.triads.size(); ++k) {
      const bool acc = spec.triads[k].kind == TriadKind::Accelerometer;
      const double sigma = acc ? spec.acc_noise_mg : spec.mag_noise_nT;
      const Eigen::Vector3d noise = normal_vector(normal, sigma);
      step.readings.push_back(C[k] * (H_W * field[k]) + spec.triads[k].offset + noise);
    }
    rec.steps.push_back(std::move(step));
  }
}

}  // namespace

const char* to_string(Preset p) {
  switch (p) {
    case Preset::Paper: return "paper";
    case Preset::Random: return "random";
    case Preset::Aligned: return "aligned";
  }
  return "?";
}

Preset preset_from_string(std::string_view name) {
  for (Preset p : {Preset::Paper, Preset::Random, Preset::Aligned})
    if (name == to_string(p)) return p;
  throw ArgumentError(fmt::format("unknown simulation preset '{}' (paper, random, aligned)", name));
}

void turn_triad(SimulationSpec& spec, const std::string& name, const Eigen::Vector3d& delta_deg) {
  if (!delta_deg.allFinite()) throw ArgumentError("a triad's turn must be finite (deg)");
  for (auto& t : spec.triads)
    if (t.name == name) {
      t.misalignment_deg += delta_deg;
      return;
    }
  std::string names;
  for (const auto& t : spec.triads) names += (names.empty() ? "" : ", ") + t.name;
  throw ArgumentError(fmt::format("no triad '{}' to turn (the unit has {})", excerpt(name), names));
}

SimulationSpec simulation_preset(Preset preset, std::uint64_t seed) {
  SimulationSpec spec;
  spec.seed = seed;
  std::mt19937_64 rng(seed ^ 0x9E3779B97F4A7C15ULL);
  std::normal_distribution<double> acc_off(0.0, 15.0), mag_off(0.0, 300.0);
  std::uniform_real_distribution<double> ang(-3.0, 3.0);
  const std::vector<std::string> names{"acc", "mag1", "mag2"};
  for (int k = 0; k < 3; ++k) {
    SimTriad t;
    t.name = names[k];
    t.kind = k == 0 ? TriadKind::Accelerometer : TriadKind::Magnetometer;
    if (preset == Preset::Paper) t.misalignment_deg = paper_table1()[static_cast<std::size_t>(k)].misalignment_deg;
    else if (preset == Preset::Random) t.misalignment_deg = {ang(rng), ang(rng), ang(rng)};
    if (preset != Preset::Aligned)
      for (int a = 0; a < 3; ++a) t.offset[a] = k == 0 ? acc_off(rng) : mag_off(rng);
    spec.triads.push_back(t);
  }
  return spec;
}

namespace {

/// The truth of the unit and the procedure's fixed conditions (gravity, tilt, fields).
void set_unit_truth(SimulationTruth& truth, const SimulationSpec& spec, double g, const Eigen::Vector2d& tilt,
                    const Eigen::Vector3d& axis, const std::vector<Eigen::Vector3d>& field) {
  truth.gravity_mg = g;
  truth.tilt_deg = tilt / kDeg;
  // The ml model's tilt angles Θ = Tx(τx) Ty(τy), with the axis Θᵀ e_z.
  truth.parameters.tilt = Eigen::Vector2d(-std::asin(axis[1]), std::atan2(axis[0], axis[2]));
  for (std::size_t k = 0; k < spec.triads.size(); ++k) {
    truth.parameters.angles.push_back(spec.triads[k].misalignment_deg * kDeg);
    truth.parameters.offsets.push_back(spec.triads[k].offset);
    truth.parameters.fields.push_back(field[k]);
    truth.scalar_K.push_back(Eigen::Matrix3d::Identity());
  }
}

}  // namespace

namespace {

/// The field's change since the procedure's start at time `t_s` (nT), turned from true north,
/// east, down into W: x magnetic West (true azimuth h = 270° + D), y magnetic North, z down;
/// zero without a variation or a time.
Eigen::Vector3d variation_W(const SimulationSpec& spec, const std::optional<double>& t_s) {
  if (!spec.field_variation || !t_s) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d d = field_variation_nT(*spec.field_variation, spec.start_utc_s, *t_s);
  const double h = (270.0 + spec.declination_deg) * kDeg;
  return {d[0] * std::cos(h) + d[1] * std::sin(h), -d[0] * std::sin(h) + d[1] * std::cos(h), d[2]};
}

}  // namespace

Simulation simulate_procedure(const SimulationSpec& spec) {
  if (spec.triads.empty()) throw ArgumentError("simulation: no triads");
  if (spec.roll_steps < 1 || spec.azimuth_steps < 1) throw ArgumentError("simulation: no steps");
  if (spec.static_shots < 0) throw ArgumentError("simulation: a negative number of static shots");
  check_simulated_count(spec.static_shots, kMaxSimulatedItems, "simulation: the static shots");
  std::mt19937_64 rng(spec.seed);
  std::normal_distribution<double> N01(0.0, 1.0);
  auto normal = [&](double sigma) { return sigma * N01(rng); };
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX();

  Simulation sim;
  Recording& rec = sim.recording;
  rec.source = "simulation";
  for (const auto& t : spec.triads) rec.triads.push_back(Triad{t.name, t.kind});

  const double g = spec.gravity_mg * (1.0 + normal(spec.gravity_rel_sigma));
  // Turntable axis in W: its x and y components are the tilt (as in the shared examples).
  const double tilt_y = normal(spec.tilt_deg) * kDeg;  // drawn first, as gcc drew it (normal_vector)
  const Eigen::Vector2d tilt(normal(spec.tilt_deg) * kDeg, tilt_y);
  const Eigen::Vector3d axis = Eigen::Vector3d(tilt[0], tilt[1], 1.0).normalized();
  Eigen::Vector3d earth = spec.field_W_nT;
  earth[0] += normal(spec.pointing_nT);

  std::vector<Eigen::Vector3d> field(spec.triads.size());
  std::vector<Eigen::Matrix3d> C(spec.triads.size());
  for (std::size_t k = 0; k < spec.triads.size(); ++k) {
    C[k] = sensor_from_housing(spec.triads[k].misalignment_deg * kDeg);
    if (spec.triads[k].kind == TriadKind::Accelerometer) {
      field[k] = Eigen::Vector3d(0.0, 0.0, g);
    } else {
      field[k] = earth + normal_vector(normal, spec.gradient_nT);
    }
  }

  auto& truth = sim.truth;
  set_unit_truth(truth, spec, g, tilt, axis, field);

  if (spec.field_variation && !(spec.step_interval_s > 0))
    throw ArgumentError("simulation: a field variation needs the steps' times (a step interval above 0 s)");
  int order = 0;  // the step's place in the procedure: its time
  for (StepKind r : {StepKind::Roll, StepKind::Azimuth}) {
    const int n = r == StepKind::Roll ? spec.roll_steps : spec.azimuth_steps;
    // Diurnal drift, common to the magnetometers: linear over the rotation.
    const Eigen::Vector3d drift = normal_vector(normal, spec.drift_nT);
    for (int s = 0; s < n; ++s, ++order) {
      const double nominal = 360.0 * s / n;
      const double actual = (nominal + normal(spec.step_error_deg)) * kDeg;
      (r == StepKind::Roll ? truth.parameters.roll : truth.parameters.azimuth).push_back(actual);
      Eigen::Matrix3d H_W = r == StepKind::Roll ? passive(actual, X) : passive(actual, axis);
      if (r == StepKind::Roll && s == spec.bumped_step) H_W = passive(spec.bump_deg * kDeg, Eigen::Vector3d::UnitY()) * H_W;
      Step step;
      step.rotation = r;
      step.index = s;
      if (!spec.blank_angles) step.nominal_deg = nominal;
      const double frac = n > 1 ? static_cast<double>(s) / (n - 1) : 0.0;
      if (spec.step_interval_s > 0) step.time_utc_s = spec.start_utc_s + order * spec.step_interval_s;
      const Eigen::Vector3d varied = variation_W(spec, step.time_utc_s);  // the base station's, in W
      for (std::size_t k = 0; k < spec.triads.size(); ++k) {
        const bool acc = spec.triads[k].kind == TriadKind::Accelerometer;
        const Eigen::Vector3d f_W = acc ? field[k] : Eigen::Vector3d(field[k] + frac * drift + varied);
        const double sigma = acc ? spec.acc_noise_mg : spec.mag_noise_nT;
        const Eigen::Vector3d noise = normal_vector(normal, sigma);
        step.readings.push_back(C[k] * (H_W * f_W) + spec.triads[k].offset + noise);
      }
      rec.steps.push_back(std::move(step));
    }
  }
  add_static_shots(spec, C, field, rng, rec);
  return sim;
}

namespace {

/// A triad's K drawn within the spec's limits. Sensor axes in the misaligned frame: x along
/// it, y tilted toward x by the xy non-orthogonality, z tilted toward x and y; rows of K are
/// sensitivity × axis.
Eigen::Matrix3d draw_scale_matrix(std::mt19937_64& rng, std::uniform_real_distribution<double>& U, const ScatterSpec& ps) {
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  const double nx = U(rng) * ps.non_orthogonality_deg * kDeg, ny = U(rng) * ps.non_orthogonality_deg * kDeg,
               nz = U(rng) * ps.non_orthogonality_deg * kDeg;
  const Eigen::Vector3d ax = X, ay = Eigen::AngleAxisd(-nx, Z) * Y,
                        az = Eigen::AngleAxisd(nz, X) * (Eigen::AngleAxisd(-ny, Y) * Z);
  Eigen::Matrix3d K;
  K.row(0) = (1.0 + U(rng) * ps.scale_error) * ax.transpose();
  K.row(1) = (1.0 + U(rng) * ps.scale_error) * ay.transpose();
  K.row(2) = (1.0 + U(rng) * ps.scale_error) * az.transpose();
  return K;
}

}  // namespace

Simulation simulate_scatter_procedure(const SimulationSpec& spec, const ScatterSpec& ps) {
  if (spec.triads.empty()) throw ArgumentError("simulation: no triads");
  if (ps.groups < 1 || ps.group_steps < 1 || ps.static_shots < 0) throw ArgumentError("simulation: no roll groups");
  check_simulated_count(ps.static_shots, kMaxSimulatedItems, "simulation: the static shots");
  check_simulated_count(static_cast<double>(ps.groups) * ps.group_steps, kMaxSimulatedItems, "simulation: the roll steps");
  std::mt19937_64 rng(spec.seed);
  std::normal_distribution<double> N01(0.0, 1.0);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  auto normal = [&](double sigma) { return sigma * N01(rng); };
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();

  Simulation sim;
  Recording& rec = sim.recording;
  rec.source = "simulation (scatter + roll groups)";
  for (const auto& t : spec.triads) rec.triads.push_back(Triad{t.name, t.kind});
  const double g = spec.gravity_mg * (1.0 + normal(spec.gravity_rel_sigma));
  std::vector<Eigen::Vector3d> field(spec.triads.size());
  std::vector<Eigen::Matrix3d> A(spec.triads.size());  // reading = A f_H + o, A = K C
  auto& truth = sim.truth;
  truth.gravity_mg = g;
  for (std::size_t k = 0; k < spec.triads.size(); ++k) {
    const bool acc = spec.triads[k].kind == TriadKind::Accelerometer;
    field[k] = acc ? Eigen::Vector3d(0.0, 0.0, g)
                   : Eigen::Vector3d(spec.field_W_nT + normal_vector(normal, spec.gradient_nT));
    const Eigen::Matrix3d K = draw_scale_matrix(rng, U, ps);
    A[k] = K * sensor_from_housing(spec.triads[k].misalignment_deg * kDeg);
    truth.scalar_K.push_back(K);
    truth.parameters.angles.push_back(spec.triads[k].misalignment_deg * kDeg);
    truth.parameters.offsets.push_back(spec.triads[k].offset);
    truth.parameters.fields.push_back(field[k]);
  }
  auto shoot = [&](Step step, const Eigen::Matrix3d& H_W) {
    for (std::size_t k = 0; k < spec.triads.size(); ++k) {
      const double sigma = spec.triads[k].kind == TriadKind::Accelerometer ? spec.acc_noise_mg : spec.mag_noise_nT;
      const Eigen::Vector3d u = A[k] * (H_W * field[k]);
      const Eigen::Vector3d distorted =
          linearised_reading<double>(u, spec.triads[k].nonlinearity.data(),
                                     NonlinearShape{kMaxNonlinearDegree, spec.triads[k].nonlinearity_cross}, field[k].norm());
      step.readings.push_back(distorted + spec.triads[k].offset +
                              normal_vector(normal, sigma));
    }
    rec.steps.push_back(std::move(step));
  };
  for (int s = 0; s < ps.static_shots; ++s) {
    const Eigen::Quaterniond q(draw_vector<4>(N01, rng).normalized());
    shoot(Step{StepKind::Static, "scatter", s, std::nullopt, std::nullopt, std::nullopt, std::nullopt, {}, 0}, q.toRotationMatrix());
  }
  int roll_shot = 0;
  for (int gi = 0; gi < ps.groups; ++gi) {
    const double azimuth = (gi * ps.group_spacing_deg + 10.0 * U(rng)) * kDeg, pitch = U(rng) * ps.pitch_deg * kDeg;
    for (int s = 0; s < ps.group_steps; ++s, ++roll_shot) {
      const double nominal = 360.0 * s / ps.group_steps;
      const double phi = (nominal + normal(spec.step_error_deg)) * kDeg;
      // The housing: pointed (azimuth about the vertical, then pitch), then rolled.
      Eigen::Matrix3d H_W = (Eigen::AngleAxisd(azimuth, Z) * Eigen::AngleAxisd(pitch, Y) * Eigen::AngleAxisd(phi, X))
                                .toRotationMatrix().transpose();
      if (roll_shot == spec.bumped_step) H_W = passive(spec.bump_deg * kDeg, Y) * H_W;
      Step step;
      step.rotation = StepKind::Roll;
      step.group = std::string(1, static_cast<char>('A' + gi));
      step.index = s;
      if (!spec.blank_angles) step.nominal_deg = nominal;
      shoot(step, H_W);
    }
  }
  rec.sort_steps();
  return sim;
}

SimulatedLog simulate_log(const SimulationSpec& spec, const LogSpec& log) {
  if (!(log.rate_hz > 0) || !(log.dwell_s > 0) || log.move_s < 0) throw ArgumentError("simulation: bad log timing");
  // The procedure's truth (step angles, tilt, fields) from the per-step simulator, noise-free.
  SimulationSpec quiet = spec;
  quiet.acc_noise_mg = quiet.mag_noise_nT = 0.0;
  const Simulation base = simulate_procedure(quiet);
  SimulatedLog out;
  out.truth = base.truth;
  const auto& tp = base.truth.parameters;
  const Eigen::Vector3d axis =
      Eigen::Vector3d(base.truth.tilt_deg[0] * kDeg, base.truth.tilt_deg[1] * kDeg, 1.0).normalized();
  std::vector<Eigen::Matrix3d> C;
  for (const auto& t : spec.triads) C.push_back(sensor_from_housing(t.misalignment_deg * kDeg));
  // Each step's housing orientation H_W (f_H = H_W f_W), in procedure order.
  std::vector<Eigen::Quaterniond> pose;
  for (double a : tp.roll) pose.emplace_back(passive(a, Eigen::Vector3d::UnitX()));
  for (double a : tp.azimuth) pose.emplace_back(passive(a, axis));

  std::mt19937_64 rng(spec.seed ^ 0x5DEECE66DULL);
  std::normal_distribution<double> N01(0.0, 1.0);
  const double per_dwell = std::floor(log.dwell_s * log.rate_hz);
  SampleLogWriter::Columns columns;
  for (const auto& t : spec.triads) columns.triads.push_back(t.name);
  if (log.marker) columns.id = "label";
  const SampleLogWriter writer(columns);
  std::string& csv = out.csv;
  writer.header(csv);
  out.dwell_means.source = "simulated log (dwell means)";
  for (const auto& t : spec.triads) out.dwell_means.triads.push_back(Triad{t.name, t.kind});
  const double dt = 1.0 / log.rate_hz;
  double t = 0.0;
  std::vector<Eigen::Vector3d> m(spec.triads.size());
  auto sample = [&](const Eigen::Matrix3d& H_W, const char* label, std::vector<Eigen::Vector3d>* sum) {
    for (std::size_t k = 0; k < spec.triads.size(); ++k) {
      const double sigma = (spec.triads[k].kind == TriadKind::Accelerometer ? spec.acc_noise_mg : spec.mag_noise_nT) *
                           std::sqrt(per_dwell);
      m[k] = C[k] * (H_W * tp.fields[k]) + spec.triads[k].offset + sigma * draw_vector<3>(N01, rng);
      if (sum) (*sum)[k] += m[k];
    }
    writer.row(csv, t, label, m);
    t += dt;
  };
  const std::size_t n_roll = tp.roll.size();
  for (std::size_t i = 0; i < pose.size(); ++i) {
    const bool roll = i < n_roll;
    std::vector<Eigen::Vector3d> sum(spec.triads.size(), Eigen::Vector3d::Zero());
    const Eigen::Matrix3d H_W = pose[i].toRotationMatrix();
    for (int s = 0; s < static_cast<int>(per_dwell); ++s) sample(H_W, roll ? "roll" : "azimuth", &sum);
    Step step;
    step.rotation = roll ? StepKind::Roll : StepKind::Azimuth;
    step.index = static_cast<int>(roll ? i : i - n_roll);
    if (!spec.blank_angles) step.nominal_deg = 360.0 * step.index / static_cast<double>(roll ? n_roll : tp.azimuth.size());
    for (auto& v : sum) step.readings.push_back(v / per_dwell);
    out.dwell_means.steps.push_back(std::move(step));
    if (i + 1 < pose.size()) {
      const int moves = static_cast<int>(std::floor(log.move_s * log.rate_hz));
      for (int s = 1; s <= moves; ++s) {
        // A smooth turn (cosine speed profile) from this pose to the next.
        const double u = 0.5 - 0.5 * std::cos(kPi * s / (moves + 1));
        sample(pose[i].slerp(u, pose[i + 1]).toRotationMatrix(), "", nullptr);
      }
    }
  }
  return out;
}

namespace {

/// The coil's dipole field (nT, N) at a magnetometer at `position_H` (m, housing): the simulator's
/// own, B = 100 (3 (m·û) û − m) / r³ with r from the coil to the sensor (µ₀/4π = 100 nT·m/A).
Eigen::Vector3d coil_field_at(const TrackingEpoch& ep, const Eigen::Matrix3d& H_N, const Eigen::Vector3d& position_H) {
  const Eigen::Vector3d d = H_N.transpose() * position_H - ep.position_N;
  const double r = d.norm();
  const Eigen::Vector3d u = d / r;
  return 100.0 * (3.0 * ep.moment_N.dot(u) * u - ep.moment_N) / (r * r * r);
}

}  // namespace

void check_simulated_count(double count, double limit, const char* what) {
  if (!(count <= limit))
    throw ArgumentError(fmt::format("{}: {:g} is beyond the simulator's limit of {:g}", what, count, limit));
}

std::vector<TrackingEpoch> simulate_tracking(const SimulationSpec& unit, const TrackingSimSpec& spec) {
  std::mt19937_64 rng(spec.seed);
  std::normal_distribution<double> N01(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  check_simulated_count(spec.epochs, kMaxSimulatedItems, "simulation: the tracking epochs");
  std::vector<TrackingEpoch> out;
  std::vector<Eigen::Matrix3d> C;
  for (const auto& t : unit.triads) C.push_back(sensor_from_housing(t.misalignment_deg * kDeg));
  for (int e = 0; e < spec.epochs; ++e) {
    const double A = 2 * kPi * U(rng), P = (30 * U(rng) - 15) * kDeg, R = 2 * kPi * U(rng) - kPi;
    // f_H = Tx(R) Ty(P) Tz(A) f_N, from active rotations.
    const Eigen::Matrix3d H_N = detail::housing_from_nav(A, P, R);
    const double range = spec.min_range_m + (spec.max_range_m - spec.min_range_m) * U(rng);
    const double off = 30 * kDeg * std::sqrt(U(rng)), dir = 2 * kPi * U(rng);
    const Eigen::Vector3d ahead_H(std::cos(off), std::sin(off) * std::cos(dir), std::sin(off) * std::sin(dir));
    TrackingEpoch ep;
    ep.position_N = H_N.transpose() * (range * ahead_H);
    ep.moment_N = -spec.moment_Am2 * ep.position_N.normalized();
    ep.pose_rad = Eigen::Vector3d(A, P, R);
    const Eigen::Vector3d g_N(0, 0, unit.gravity_mg);
    std::size_t mag = 0;
    for (std::size_t k = 0; k < unit.triads.size(); ++k) {
      const bool acc = unit.triads[k].kind == TriadKind::Accelerometer;
      const double sigma = acc ? unit.acc_noise_mg : unit.mag_noise_nT;
      const Eigen::Vector3d n = sigma * draw_vector<3>(N01, rng);
      ep.earth.push_back(C[k] * (H_N * (acc ? g_N : spec.field_N_nT)) + unit.triads[k].offset + n);
      if (acc) continue;
      const Eigen::Vector3d B = coil_field_at(ep, H_N, spec.mag_positions_H.at(mag++));
      const Eigen::Vector3d nc = spec.coil_noise_nT * draw_vector<3>(N01, rng);
      ep.coil.push_back(C[k] * (H_N * B) + nc);
    }
    out.push_back(std::move(ep));
  }
  return out;
}

namespace {

/// Writes a tracking log's samples epoch by epoch: the unit, the log's conditions, the
/// triads' misalignments, the mains' direction and the random draws shared over the log.
struct TrackingLogWriter {
  const SimulationSpec& unit;
  const TrackingLogSpec& spec;
  const TrackingSimSpec& placement;
  SampleLogWriter log;
  std::vector<Eigen::Matrix3d> C;
  std::mt19937_64 rng;
  Eigen::Vector3d mains_dir = Eigen::Vector3d::UnitX();
  std::normal_distribution<double> N01{0.0, 1.0};  // one of each over the log: the same draws
  std::uniform_real_distribution<double> U{0.0, 1.0};

  /// The coil's field at each magnetometer per unit current (nT), in the sensors' frames.
  std::vector<Eigen::Vector3d> coil_fields(const TrackingEpoch& ep, const Eigen::Matrix3d& H_N) const {
    std::vector<Eigen::Vector3d> coil_S(unit.triads.size(), Eigen::Vector3d::Zero());
    std::size_t mag = 0;
    for (std::size_t k = 0; k < unit.triads.size(); ++k) {
      if (unit.triads[k].kind == TriadKind::Accelerometer) continue;
      coil_S[k] = C[k] * (H_N * coil_field_at(ep, H_N, placement.mag_positions_H.at(mag++)));
    }
    return coil_S;
  }

  /// One epoch's samples from t0 (s): the coil's square wave (settling from each switch), the
  /// Earth's field drifting, mains along one direction, white noise.
  void write_epoch(std::string& csv, std::size_t e, const TrackingEpoch& ep, const Eigen::Matrix3d& H_N, double t0) {
    const std::vector<Eigen::Vector3d> coil_S = coil_fields(ep, H_N);
    const double f = spec.synchronous ? spec.coil_frequency_hz : spec.coil_frequency_hz * (1.0 - spec.frequency_error);
    const double phase = spec.synchronous ? 0.0 : U(rng) / f;  // s
    const double polarity = spec.synchronous ? 1.0 : (U(rng) < 0.5 ? -1.0 : 1.0);
    const Eigen::Vector3d drift = spec.drift_nT_per_min / 60.0 * draw_vector<3>(N01, rng).normalized();
    const double mains_phase = 2 * kPi * U(rng);
    const int samples = static_cast<int>(std::lround(spec.rate_hz * spec.window_s));
    const std::string epoch = std::to_string(e);
    std::vector<Eigen::Vector3d> readings(unit.triads.size());
    for (int i = 0; i < samples; ++i) {
      const double t = static_cast<double>(i) / spec.rate_hz;
      // The square wave: its state and the time since its last switch.
      const double cycles = (t + phase) * f;
      const double frac = cycles - std::floor(cycles);
      const int state = frac < 0.5 ? 1 : -1;
      const double since = (frac < 0.5 ? frac : frac - 0.5) / f;
      // The current settles from the previous state: s(t) = state (1 − 2 e^{−since/τ}).
      const double current = polarity * state * (1.0 - 2.0 * std::exp(-since / spec.settle_tau_s));
      const double mains = spec.mains_nT * std::sin(2 * kPi * spec.mains_hz * (t0 + t) + mains_phase);
      for (std::size_t k = 0, mag = 0; k < unit.triads.size(); ++k) {
        const bool acc = unit.triads[k].kind == TriadKind::Accelerometer;
        const double sigma = acc ? spec.acc_noise_mg : spec.mag_noise_nT;
        Eigen::Vector3d m;
        if (acc) {
          m = C[k] * (H_N * Eigen::Vector3d(0, 0, unit.gravity_mg));
        } else {
          const Eigen::Vector3d field = placement.field_N_nT + drift * (t0 + t);
          const Eigen::Vector3d bha = mag < spec.interference_H.size() ? spec.interference_H[mag] : Eigen::Vector3d::Zero();
          ++mag;
          m = C[k] * (H_N * field + bha) + current * coil_S[k] + mains * mains_dir;
        }
        m += unit.triads[k].offset + sigma * draw_vector<3>(N01, rng);
        readings[k] = m;
      }
      log.row(csv, t0 + t, epoch, readings, state, ep.moment_N, spec.md_m.value_or(0.0));
    }
  }
};

}  // namespace

SimulatedTrackingLog simulate_tracking_log(const SimulationSpec& unit, const TrackingLogSpec& spec) {
  // The placements (pose, coil position and moment) of simulate_tracking, its readings unused.
  const double epochs = spec.placements.empty() ? spec.placement.epochs : static_cast<double>(spec.placements.size());
  check_simulated_count(epochs * spec.window_s * spec.rate_hz, kMaxSimulatedSamples,
                        "simulation: the tracking log's samples (epochs × window × rate)");
  TrackingSimSpec placement = spec.placement;
  placement.coil_noise_nT = 0.0;
  SimulatedTrackingLog out;
  out.epochs = spec.placements.empty() ? simulate_tracking(unit, placement) : spec.placements;
  SampleLogWriter::Columns columns;
  for (const auto& t : unit.triads) columns.triads.push_back(t.name);
  columns.id = "epoch";
  columns.coil_state = spec.synchronous;
  columns.coil_moment = true;
  columns.md = spec.md_m.has_value();
  columns.time_decimals = 5;
  columns.reading_decimals = 3;
  TrackingLogWriter writer{unit, spec, placement, SampleLogWriter(columns), {}, std::mt19937_64(spec.placement.seed + 7919)};
  for (const auto& t : unit.triads) writer.C.push_back(sensor_from_housing(t.misalignment_deg * kDeg));
  std::string& csv = out.csv;
  writer.log.header(csv);
  auto& N01 = writer.N01;
  auto& rng = writer.rng;
  writer.mains_dir = draw_vector<3>(N01, rng).normalized();
  std::vector<TrackingTruthEpoch> truth;
  double t0 = 0.0;
  for (std::size_t e = 0; e < out.epochs.size(); ++e) {
    TrackingEpoch& ep = out.epochs[e];
    const Eigen::Vector3d A = ep.pose_rad;
    const Eigen::Matrix3d H_N = (Eigen::AngleAxisd(A[0], Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(A[1], Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(A[2], Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix()
                                    .transpose();
    writer.write_epoch(csv, e, ep, H_N, t0);
    // The moment is that of positive current (the log's coil_m_*); without coil_state the
    // polarity is the fit's to find.
    truth.push_back({ep.position_N, A, ep.moment_N});
    ep.earth.clear(), ep.coil.clear();
    t0 += spec.window_s + 1.0;  // a second between epochs
  }
  const TrackingTruthConditions conditions{spec.placement.moment_Am2, spec.rate_hz,     spec.window_s,
                                           spec.coil_frequency_hz,     spec.synchronous, spec.frequency_error,
                                           spec.mag_noise_nT,          spec.acc_noise_mg, spec.mains_nT,
                                           spec.drift_nT_per_min,      spec.settle_tau_s};
  out.truth_json = tracking_truth_to_json(truth, conditions);
  return out;
}

std::string truth_to_json(const Simulation& sim) {
  nlohmann::ordered_json j;
  j["format"] = "hddcal.truth.v1";
  const auto& p = sim.truth.parameters;
  for (std::size_t k = 0; k < sim.recording.triads.size(); ++k) {
    auto& t = j[sim.recording.triads[k].name];
    t["azimuth"] = p.angles[k][0] / kDeg;
    t["pitch"] = p.angles[k][1] / kDeg;
    t["roll"] = p.angles[k][2] / kDeg;
    t["offset"] = {p.offsets[k][0], p.offsets[k][1], p.offsets[k][2]};
    if (sim.recording.triads[k].kind == TriadKind::Magnetometer)
      t["field_W_nT"] = {p.fields[k][0], p.fields[k][1], p.fields[k][2]};
  }
  j["g_mg"] = sim.truth.gravity_mg;
  j["tilt_deg"] = {sim.truth.tilt_deg[0], sim.truth.tilt_deg[1]};
  std::vector<double> roll, az;
  for (double a : p.roll) roll.push_back(a / kDeg);
  for (double a : p.azimuth) az.push_back(a / kDeg);
  j["roll_angles_deg"] = roll;
  j["azimuth_angles_deg"] = az;
  return j.dump(1) + "\n";
}

}  // namespace hddcal
