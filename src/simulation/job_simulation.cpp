#include "hddcal/simulation/job_simulation.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "hddcal/core/calendar_date.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/atomic_output.hpp"
#include "hddcal/io/bha_json.hpp"
#include "hddcal/io/procedure_writer.hpp"
#include "hddcal/simulation/shots_simulation.hpp"
#include "hddcal/io/iaga2002.hpp"

#include <fstream>
#include <iterator>
#include "hddcal/navigation/survey/geomagnetic_model.hpp"
#include "simulation/sim_crossing.hpp"

namespace hddcal {
namespace {

/// The folder JobSpec's paths are built in before they are written relative to it.
const std::filesystem::path kFolder = "/job";

/// The BHA of a job's unit: the magnetometers at ±0.5 m, the drill pipe 2.5 m behind the
/// centre, the motor 2.0 m ahead.
BhaGeometry job_bha(int poles) {
  BhaGeometry g;
  g.magnetometers = {"mag1", "mag2"};
  g.positions_m = {0.5, -0.5};
  g.steel_behind_m = -2.5;
  if (poles == 2) g.steel_ahead_m = 2.0;
  return g;
}

JobSite draw_site(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  JobSite s;
  s.latitude_deg = -60.0 + 120.0 * U(rng);
  s.longitude_deg = -180.0 + 360.0 * U(rng);
  s.height_m = 200.0 * U(rng);
  const int year = 2026 + static_cast<int>(4 * U(rng)), month = 1 + static_cast<int>(12 * U(rng)),
            day = 1 + static_cast<int>(28 * U(rng));
  s.date = calendar_date(std::min(year, 2029), std::min(month, 12), std::min(day, 28)).to_string();
  return s;
}

/// The crossing of the job: the design at the site's drawn local field, the BHA drawn.
BoreSpec job_bore(const JobSimSpec& spec, std::mt19937_64& rng, const SiteReference& ref, double* declination_deg) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  BoreSpec b;
  b.length_m = spec.length_m, b.depth_m = spec.depth_m, b.entry_deg = spec.entry_deg, b.exit_deg = spec.exit_deg;
  b.radius_m = spec.radius_m, b.spacing_m = spec.spacing_m;
  b.tool_sag_deg = spec.tool_sag_deg, b.tool_misalignment_deg = spec.tool_misalignment_deg;
  b.md_stretch = spec.md_stretch, b.md_sigma_m = spec.md_sigma_m;
  b.seed = rng();
  const double heading_true = spec.heading_true_deg ? *spec.heading_true_deg : 360.0 * U(rng);
  b.field_N_nT = draw_local_field(ref.field_nT, rad2deg(ref.dip_rad), rad2deg(ref.declination_rad),
                                  ref.field_sigma_nT.value_or(0.0), rad2deg(ref.dip_sigma_rad.value_or(0.0)),
                                  rad2deg(ref.declination_sigma_rad.value_or(0.0)), rng(), declination_deg);
  b.declination_deg = *declination_deg;
  b.heading_deg = heading_true - *declination_deg;
  const int poles = spec.poles >= 0 ? spec.poles : static_cast<int>(3 * U(rng)) % 3;
  if (poles > 0) {
    b.bha = job_bha(poles);
    for (int j = 0; j < poles; ++j) {
      // The strength giving the drawn field at the nearer magnetometer: p = B d².
      const double end = j == 0 ? *b.bha->steel_behind_m : *b.bha->steel_ahead_m;
      const double d = j == 0 ? -0.5 - end : end - 0.5;
      const double field = spec.pole_min_nT + (spec.pole_max_nT - spec.pole_min_nT) * U(rng);
      b.poles_nT_m2.push_back((U(rng) < 0.5 ? -1.0 : 1.0) * field * d * d);
    }
  }
  for (int k = 0; k < 2; ++k)
    b.cross_axial_nT.emplace_back(spec.cross_axial_nT * (2 * U(rng) - 1), spec.cross_axial_nT * (2 * U(rng) - 1));
  return b;
}

nlohmann::ordered_json vec(const Eigen::Vector3d& v) { return nlohmann::ordered_json{v[0], v[1], v[2]}; }

/// The coils: at the stations nearest every coil spacing, with their logs and their truth.
void add_coils(const JobSimSpec& spec, const SimulationSpec& unit, const BoreSpec& bore, const SimulatedBore& sb,
               std::mt19937_64& rng, SimulatedJob& out) {
  std::normal_distribution<double> N01(0.0, 1.0);
  const Eigen::Matrix3d M_T = magnetic_from_true(bore.declination_deg);
  std::vector<Eigen::Vector3d> interference;
  for (std::size_t k = 0, m = 0; k < unit.triads.size(); ++k)
    if (unit.triads[k].kind == TriadKind::Magnetometer) interference.push_back(bore_interference_at(bore, unit.triads[k].name, m++));
  const double total = sb.stations.back().md_m;
  for (int c = 1; spec.coil_spacing_m > 0 && c * spec.coil_spacing_m < total; ++c) {
    std::size_t best = 0;
    for (std::size_t i = 0; i < sb.stations.size(); ++i)
      if (std::abs(sb.stations[i].md_m - c * spec.coil_spacing_m) < std::abs(sb.stations[best].md_m - c * spec.coil_spacing_m))
        best = i;
    const BoreTruthStation& t = sb.stations[best];
    const double az = t.azimuth_true_deg * kDeg;
    const Eigen::Vector3d right(-std::sin(az), std::cos(az), 0.0);
    Eigen::Vector3d coil = t.position_N + spec.coil_right_m * right;
    coil[2] = 0.0;  // on the ground, at the entry's level
    const Eigen::Vector3d moment_T(0.0, 0.0, -spec.moment_Am2);
    TrackingLogSpec log;
    log.placement.field_N_nT = bore.field_N_nT;
    log.placement.seed = rng();
    log.rate_hz = spec.rate_hz;
    log.window_s = spec.coil_window_s;
    log.interference_H = interference;
    log.md_m = t.md_recorded_m;
    for (int e = 0; e < spec.coil_epochs; ++e) {
      TrackingEpoch ep;
      ep.pose_rad = Eigen::Vector3d(t.azimuth_deg, t.pitch_deg, t.roll_deg) * kDeg;
      ep.position_N = M_T * (coil - t.position_N);
      ep.moment_N = M_T * moment_T;
      log.placements.push_back(ep);
    }
    const std::string name = fmt::format("coil-{:02d}.tracklog.csv", c);
    out.files.emplace_back(name, simulate_tracking_log(unit, log).csv);
    JobCoil jc;
    jc.log = kFolder / name;
    jc.md_m = t.md_recorded_m;
    jc.position_N = coil + spec.coil_sigma_m * Eigen::Vector3d(N01(rng), N01(rng), N01(rng));
    jc.position_sigma_m = spec.coil_sigma_m;
    jc.moment_N = moment_T;
    out.job.coils.push_back(jc);
    out.truth.coil_N.push_back(coil);
    out.truth.coil_unit_N.push_back(t.position_N);
  }
}

std::string truth_json(const SimulatedJob& out, const SimulationSpec& unit, const BoreSpec& bore, const SimulatedBore& sb) {
  nlohmann::ordered_json triads = nlohmann::ordered_json::array();
  for (const auto& t : unit.triads)
    triads.push_back({{"name", t.name}, {"misalignment_deg", vec(t.misalignment_deg)}, {"offset", vec(t.offset)}});
  nlohmann::ordered_json coils = nlohmann::ordered_json::array();
  for (std::size_t c = 0; c < out.truth.coil_N.size(); ++c)
    coils.push_back({{"md_m", out.job.coils[c].md_m},
                     {"position_m", vec(out.truth.coil_N[c])},
                     {"surveyed_m", vec(out.job.coils[c].position_N)},
                     {"unit_position_m", vec(out.truth.coil_unit_N[c])}});
  nlohmann::ordered_json stations = nlohmann::ordered_json::array();
  for (const auto& s : sb.stations)
    stations.push_back({{"md_m", s.md_m}, {"north_m", s.position_N[0]}, {"east_m", s.position_N[1]},
                        {"tvd_m", s.position_N[2]}, {"inclination_deg", s.inclination_deg},
                        {"azimuth_true_deg", s.azimuth_true_deg}});
  nlohmann::ordered_json poles = nlohmann::ordered_json::array();
  for (double p : bore.poles_nT_m2) poles.push_back(p);
  const nlohmann::ordered_json j = {{"format", "hddcal.job-truth.v1"},
                                    {"declination_deg", bore.declination_deg},
                                    {"field_N_nT", vec(bore.field_N_nT)},
                                    {"heading_true_deg", bore.heading_deg + bore.declination_deg},
                                    {"poles_nT_m2", poles},
                                    {"unit", triads},
                                    {"coils", coils},
                                    {"stations", stations}};
  return j.dump(1) + "\n";
}

}  // namespace

void JobSimSpec::validate() const {
  if (!(max_misalignment_deg >= 0 && max_misalignment_deg <= 10))
    throw ArgumentError("job simulation: the misalignments' bound must lie within 0…10°");
  if (poles < -1 || poles > 2) throw ArgumentError("job simulation: 0, 1 or 2 poles (−1: drawn)");
  if (!(pole_min_nT >= 0 && pole_max_nT >= pole_min_nT && pole_max_nT <= 1e4) || !(cross_axial_nT >= 0 && cross_axial_nT <= 1e4))
    throw ArgumentError("job simulation: the poles' fields within 0 ≤ min ≤ max ≤ 10⁴ nT, the cross-axial ≥ 0");
  if (!(coil_spacing_m >= 0) || !(coil_right_m >= 0 && coil_right_m <= 40) || !(coil_sigma_m >= 0 && coil_sigma_m <= 10) ||
      !(moment_Am2 > 0 && moment_Am2 <= 1e6))
    throw ArgumentError("job simulation: a coil spacing ≥ 0, an offset within 0…40 m, a σ within 0…10 m, a moment in (0, 10⁶]");
  if (coil_epochs < 1 || coil_epochs > 100 || !(coil_window_s > 0 && coil_window_s <= 600) || !(rate_hz >= 10 && rate_hz <= 10e3))
    throw ArgumentError("job simulation: 1–100 epochs per coil, a window in (0, 600] s, a rate within 10…10 000 Hz");
  if (site) GeodeticSite{site->latitude_deg, site->longitude_deg, site->height_m}.validate();
  if (heading_true_deg && !std::isfinite(*heading_true_deg)) throw ArgumentError("job simulation: the heading must be finite");
  // Every size bounded before anything is drawn: the coils (one per spacing along a bore at
  // most twice its length long) and their logs' samples.
  if (!(length_m > 0) || !std::isfinite(length_m)) throw ArgumentError("job simulation: the length must be > 0 m");
  const double coils = coil_spacing_m > 0 ? std::floor(2 * length_m / coil_spacing_m) : 0.0;
  if (coils > kMaxJobCoils)
    throw ArgumentError(fmt::format("job simulation: a coil every {:g} m makes up to {:g} coils, beyond {:g}", coil_spacing_m,
                                    coils, kMaxJobCoils));
  const double samples = coils * coil_epochs * coil_window_s * rate_hz;
  if (samples > kMaxJobLogSamples)
    throw ArgumentError(fmt::format("job simulation: the coils' logs would hold up to {:.3g} samples, beyond {:g}", samples,
                                    kMaxJobLogSamples));
}

/// The unit's reference shots under the site's true field (their own draws: the job's others
/// stay as they were without them).
void add_reference_shots(const JobSimSpec& spec, const SimulationSpec& unit, const BoreSpec& bore, const BaseStationRecord* base,
                         SimulatedJob& out) {
  std::mt19937_64 rng(spec.seed * 7919 + 17);
  ReferenceShotsSpec s;
  s.line_azimuth_deg = std::uniform_real_distribution<double>(0.0, 360.0)(rng);
  s.declination_deg = bore.declination_deg;
  s.seed = rng();
  if (!spec.base_station_files.empty()) s.start_utc_s = spec.start_utc_s, s.shot_interval_s = 30.0;
  s.field_variation = base;  // the shots under the same variation as the stations, from the same epoch
  SimulationSpec on_site = unit;
  on_site.field_W_nT = {0.0, bore.field_N_nT.head<2>().norm(), bore.field_N_nT.z()};
  out.files.emplace_back("shots.csv", simulate_reference_shots(on_site, s).csv);
  out.job.reference_shots = JobReferenceShots{kFolder / "shots.csv", s.line_azimuth_deg, 0.05};
}

SimulatedJob simulate_job(const JobSimSpec& spec) {
  spec.validate();
  std::mt19937_64 rng(spec.seed);
  SimulatedJob out;
  SimulationSpec unit = simulation_preset(Preset::Random, rng());
  for (auto& t : unit.triads) t.misalignment_deg *= spec.max_misalignment_deg / 3.0;
  JobSite site = spec.site ? *spec.site : draw_site(rng);
  if (!spec.base_station_files.empty() && !spec.site) {
    // A site within reach of the base station: 0.4° north-east of it (about 50 km), the date drawn.
    const BaseStationRecord b = read_iaga2002_files(spec.base_station_files);
    site.latitude_deg = b.latitude_deg + 0.4, site.longitude_deg = b.longitude_deg + 0.4, site.height_m = b.elevation_m;
  }
  const SiteReference ref = site_reference(GeomagneticModel::wmm2025(), {site.latitude_deg, site.longitude_deg, site.height_m},
                                           parse_iso_date(site.date).decimal_year());
  const BoreSpec bore = job_bore(spec, rng, ref, &out.truth.declination_deg);
  out.truth.field_N_nT = bore.field_N_nT;
  out.truth.poles_nT_m2 = bore.poles_nT_m2;
  const Simulation procedure = simulate_procedure(unit);
  std::optional<BaseStationRecord> base;
  BoreSpec drilled = bore;
  if (!spec.base_station_files.empty()) {
    base = read_iaga2002_files(spec.base_station_files);
    drilled.field_variation = &*base;
    drilled.start_utc_s = spec.start_utc_s + 600.0;  // the first station 10 min after the shots
    drilled.variation_epoch_utc_s = spec.start_utc_s;  // the site's field is the one the shots measure
    drilled.station_interval_s = spec.station_interval_s;
  }
  const SimulatedBore sb = simulate_bore(unit, drilled);
  out.truth.stations = sb.stations;

  JobSpec& job = out.job;
  job.name = fmt::format("simulated crossing, seed {}", spec.seed);
  job.procedure = kFolder / "unit.procedure.csv";
  job.site = site;
  job.stations = kFolder / "stations.csv";
  job.interference = "auto";
  job.tie_on.station.md_m = 0.0;
  job.tie_on.station.inclination_rad = sb.entry.inclination_deg * kDeg;
  job.tie_on.station.azimuth_rad = wrap_2pi(sb.entry.azimuth_true_deg * kDeg);
  job.tie_on.station.md_text = "0";
  out.files.emplace_back("job.json", "");
  out.files.emplace_back("unit.procedure.csv", recording_to_csv(procedure.recording));
  out.files.emplace_back("stations.csv", sb.stations_csv);
  // The design the crew drills to, as a plan: a station every 10 m and the exit.
  std::string plan = "md,inclination_deg,azimuth_true_deg\n";
  const double length = bore_design_length(bore);
  for (double md = 0.0;; md = std::min(md + 10.0, length)) {
    const BoreTruthStation d = bore_design_at(bore, md);
    plan += fmt::format("{:.4f},{:.6f},{:.6f}\n", md, d.inclination_deg, d.azimuth_true_deg);
    if (md >= length) break;
  }
  job.plan = kFolder / "plan.csv";
  out.files.emplace_back("plan.csv", plan);
  if (bore.bha) {
    job.bha = kFolder / "bha.json";
    out.files.emplace_back("bha.json", bha_to_json(*bore.bha));
  }
  add_coils(spec, unit, bore, sb, rng, out);
  if (spec.reference_shots) add_reference_shots(spec, unit, bore, base ? &*base : nullptr, out);
  for (std::size_t i = 0; i < spec.base_station_files.size(); ++i) {  // the record, copied as it is
    const std::string name = fmt::format("base-{}.min", i + 1);
    std::ifstream in(spec.base_station_files[i], std::ios::binary);
    out.files.emplace_back(name, std::string(std::istreambuf_iterator<char>(in), {}));
    job.base_station.push_back(kFolder / name);
  }
  out.files.front().second = job_spec_to_json(job, kFolder);
  out.files.emplace_back("truth.json", truth_json(out, unit, bore, sb));
  return out;
}

void write_simulated_job(const SimulatedJob& job, const std::filesystem::path& folder) {
  std::filesystem::create_directories(folder);
  std::vector<std::pair<std::filesystem::path, std::string>> files;
  for (const auto& [name, text] : job.files) files.emplace_back(folder / name, text);
  write_files_atomic(files);
}

}  // namespace hddcal
