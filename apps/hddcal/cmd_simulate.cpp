// hddcal simulate [--preset paper|random|aligned] -o PROCEDURE.csv [--truth TRUTH.json]
// hddcal simulate --crossing PREFIX [--coil-every M] [--coil-offset RIGHT,TVD] [--bad-fix I,EAST] ...
// hddcal simulate --intersect PREFIX [--gap M] [--meet F] [the crossing's options]
// hddcal simulate --job DIR [--job-poles N] [--job-heading DEG] [--seed N]
// hddcal simulate --thermal PREFIX [--drift-scale S] [--chamber-temperatures T,...] [--station-temperatures T,...]
#include <fmt/format.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "commands.hpp"
#include "format.hpp"
#include "hddcal/core/calendar_date.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/io/iaga2002.hpp"
#include "hddcal/simulation/shots_simulation.hpp"
#include "hddcal/simulation/storm_simulation.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/bha_json.hpp"
#include "hddcal/io/site_reference_json.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/simulation/bore_simulation.hpp"
#include "hddcal/simulation/crossing_simulation.hpp"
#include "hddcal/simulation/intersect_simulation.hpp"
#include "hddcal/simulation/job_simulation.hpp"
#include "hddcal/io/atomic_output.hpp"
#include "hddcal/simulation/simulation.hpp"
#include "hddcal/simulation/thermal_simulation.hpp"
#include "site_option.hpp"

namespace hddcal::cli {

namespace {

struct BoreArgs {
  std::string bore, bore_truth, bha, reference_out;
  std::vector<double> poles, cross;
  SiteArgs site;
  BoreSpec spec;
};

/// The crossing of the arguments: its BHA with poles and cross-axial fields, and at a site the
/// local field drawn within the WMM2025's σ of the model (whose reference goes to
/// --reference-out, what a surveyor would take).
BoreSpec bore_spec_of(const BoreArgs& b, std::uint64_t seed, std::vector<std::pair<std::filesystem::path, std::string>>& files) {
  BoreSpec bore = b.spec;
  bore.seed = seed;
  if (b.bha.empty()) {
    refuse_unused({{"--poles", !b.poles.empty()}, {"--cross-axial", !b.cross.empty()}}, "without --bha");
  } else {
    bore.bha = read_bha(b.bha);
    bore.poles_nT_m2 = b.poles;
    if (b.cross.size() % 2 != 0) throw ArgumentError("--cross-axial: give Y,Z (nT) per magnetometer");
    for (std::size_t i = 0; i + 1 < b.cross.size(); i += 2) bore.cross_axial_nT.emplace_back(b.cross[i], b.cross[i + 1]);
  }
  if (!b.site.given()) {
    refuse_unused({{"--reference-out", !b.reference_out.empty()}}, "without --site");
    return bore;
  }
  const SiteAt at = site_at(b.site);
  const GeomagneticModel& model = GeomagneticModel::wmm2025();
  const SiteReference r = site_reference(model, at.site, at.decimal_year, b.site.extrapolate);
  double declination = 0;
  bore.field_N_nT = draw_local_field(r.field_nT, rad2deg(r.dip_rad), rad2deg(r.declination_rad), *r.field_sigma_nT,
                                     rad2deg(*r.dip_sigma_rad), rad2deg(*r.declination_sigma_rad), seed + 17, &declination);
  bore.declination_deg = declination;
  if (!b.reference_out.empty()) {
    const ReferenceProvenance p{model.name(), b.site.date, at.decimal_year, at.site.longitude_deg, at.site.height_m};
    files.emplace_back(b.reference_out, site_reference_to_json(r, p));
  }
  return bore;
}

struct CrossingArgs {
  std::string prefix, intersect;
  double gap_m = 10.0, meet_fraction = 0.5;
  bool raw = false;
  CrossingSpec spec;
  std::vector<double> offset, bad_fix;
};

/// `simulate --crossing PREFIX`: PREFIX.stations.csv, .fixes.csv, .model.csv, .reference.json
/// and .truth.json of a crossing of the bore's design.
void crossing_files(const CrossingArgs& c, const BoreSpec& design, std::uint64_t seed,
                    std::vector<std::pair<std::filesystem::path, std::string>>& files) {
  CrossingSpec spec = c.spec;
  spec.bore = design;
  spec.bore.seed = seed;
  if (!c.offset.empty()) spec.coil_right_m = c.offset[0], spec.coil_tvd_m = c.offset[1];
  if (!c.bad_fix.empty()) {
    if (c.bad_fix[0] < 0 || c.bad_fix[0] != std::floor(c.bad_fix[0])) throw ArgumentError("--bad-fix: INDEX is a fix's 0-based number");
    spec.bad_fix = static_cast<int>(c.bad_fix[0]);
    spec.bad_fix_east_m = c.bad_fix[1];
  }
  if (!c.intersect.empty()) {
    IntersectSimSpec is;
    is.crossing = spec;
    is.gap_m = c.gap_m;
    is.meet_fraction = c.meet_fraction;
    is.raw = c.raw;
    if (spec.bad_fix >= 0) is.bad_fix = spec.bad_fix, is.bad_fix_m = spec.bad_fix_east_m;
    const SimulatedIntersect x = simulate_intersect(is);
    for (auto& [name, text] : intersect_files(x, c.intersect)) files.emplace_back(name, std::move(text));
    const auto tie = [](const TieOn& t) {
      return fmt::format("{:g},{:.6f},{:.6f},{:.4f},{:.4f},{:.4f}", t.station.md_m, rad2deg(t.station.inclination_rad),
                         rad2deg(t.station.azimuth_rad), t.position_N.x(), t.position_N.y(), t.position_N.z());
    };
    fmt::print("intersect: --tie-on-a {} --tie-on-b {}; {} ranging fixes\n", tie(x.tie_on_a), tie(x.tie_on_b),
               x.fixes.size());
    if (c.prefix.empty()) return;
  }
  const SimulatedCrossing x = simulate_crossing(spec);
  for (const auto& [ext, text] : std::vector<std::pair<const char*, const std::string*>>{
           {".stations.csv", &x.stations_csv}, {".fixes.csv", &x.fixes_csv}, {".model.csv", &x.model_csv},
           {".reference.json", &x.reference_json}, {".truth.json", &x.truth_json}})
    files.emplace_back(c.prefix + ext, *text);
}

struct ThermalArgs {
  std::string prefix;
  double drift_scale = 1.0;
  ThermalSimSpec spec;
};

/// `simulate --thermal PREFIX`: PREFIX.procedure.csv (at T_ref, temperature_c on every row),
/// .thermal.csv (the chamber's static shots), .stations.csv (stations at other temperatures) and
/// .truth.json of a unit whose triads drift.
void thermal_files(const ThermalArgs& t, const SimulationSpec& unit, std::uint64_t seed,
                   std::vector<std::pair<std::filesystem::path, std::string>>& files) {
  if (!(t.drift_scale >= 0)) throw ArgumentError("--drift-scale must be ≥ 0");
  ThermalSimSpec spec = t.spec;
  spec.unit = unit;
  spec.seed = seed;
  spec.drift = thermal_drift_preset(unit, t.drift_scale, seed + 7);
  const SimulatedThermal x = simulate_thermal(spec);
  files.emplace_back(t.prefix + ".procedure.csv", recording_to_csv(x.procedure.recording));
  files.emplace_back(t.prefix + ".thermal.csv", recording_to_csv(x.chamber));
  files.emplace_back(t.prefix + ".stations.csv", x.stations_csv);
  files.emplace_back(t.prefix + ".truth.json", x.truth_json);
}

void add_thermal_options(CLI::App& app, ThermalArgs& t) {
  const char* g = "Thermal (a unit whose offsets and sensitivities drift with temperature, for calibrate --thermal)";
  ThermalSimSpec& s = t.spec;
  app.add_option("--thermal", t.prefix, "write PREFIX.procedure.csv, .thermal.csv, .stations.csv, .truth.json")->group(g);
  app.add_option("--drift-scale", t.drift_scale, "the drift as a fraction of the largest (3 nT/°C, 0.1 mg/°C, 100 ppm/°C, with curvature); 0: none")
      ->group(g)->capture_default_str()->check(non_negative());
  app.add_option("--t-ref", s.reference_c, "the procedure's temperature, °C")->group(g)->capture_default_str();
  app.add_option("--chamber-temperatures", s.chamber_c, "the chamber's temperatures, °C")->group(g)->delimiter(',');
  app.add_option("--shots-per-temperature", s.shots_per_temperature, "chamber shots per temperature")->group(g)->capture_default_str()->check(at_least(1));
  app.add_option("--station-temperatures", s.station_c, "the stations' temperatures, °C")->group(g)->delimiter(',');
  app.add_option("--stations-per-temperature", s.stations_per_temperature, "stations per temperature")->group(g)->capture_default_str()->check(at_least(1));
}

/// `simulate --crossing PREFIX` and/or `--thermal PREFIX` alone (no -o): their files.
int run_prefixes(const CrossingArgs& c, const BoreSpec& design, const ThermalArgs& t, const SimulationSpec& unit,
                 std::uint64_t seed) {
  std::vector<std::pair<std::filesystem::path, std::string>> files;
  if (!c.prefix.empty() || !c.intersect.empty()) crossing_files(c, design, seed, files);
  if (!t.prefix.empty()) thermal_files(t, unit, seed + 4, files);
  std::vector<std::string> outs;
  for (const auto& f : files) outs.push_back(f.first.string());
  check_outputs({}, outs);
  write_outputs(files);
  return 0;
}

void add_crossing_options(CLI::App& app, CrossingArgs& c) {
  const char* g = "Crossing (surveys with errors and coil fixes, for path --fixes; the bore's design options apply)";
  CrossingSpec& s = c.spec;
  app.add_option("--crossing", c.prefix, "write PREFIX.stations.csv, .fixes.csv, .model.csv, .reference.json, .truth.json")->group(g);
  app.add_option("--intersect", c.intersect,
                 "write two bores that meet: PREFIX.a.stations.csv, .b.stations.csv, .ranging.csv, .model.csv, "
                 ".reference.json, .truth.json (the survey errors' and the design's options apply)")->group(g);
  app.add_option("--gap", c.gap_m, "--intersect: the ends' distance along the design, m")->group(g)->capture_default_str()->check(positive());
  app.add_option("--meet", c.meet_fraction, "--intersect: where along the design they meet (0…1)")->group(g)->capture_default_str();
  app.add_flag("--raw", c.raw,
               "--intersect: also the recordings the fixes come from: PREFIX.unit.procedure.csv and per ranging station "
               "PREFIX.ranging-NN.tracklog.csv (calibrate, then track --ranging-out)")->group(g);
  app.add_option("--coil-every", s.coil_spacing_m, "a surface coil every this many m of md (0: none)")->group(g)->capture_default_str()->check(non_negative());
  app.add_option("--coil-md", s.coil_md_m, "coils also at these md (m)")->group(g)->delimiter(',');
  app.add_option("--coil-offset", c.offset, "each coil RIGHT,TVD: m to the bore's right, its TVD (m; 0 the ground at the entry)")
      ->group(g)->delimiter(',')->expected(2);
  app.add_option("--bad-fix", c.bad_fix, "misplace fix INDEX's coil by EAST m (a fix that disagrees)")->group(g)->delimiter(',')->expected(2);
  app.add_option("--declination-error", s.declination_error_deg, "1σ of the reference's declination error, deg")->group(g)->capture_default_str()->check(non_negative());
  app.add_option("--axial-interference", s.axial_interference_nT, "1σ of the axial interference left uncorrected, nT")->group(g)->capture_default_str()->check(non_negative());
  app.add_option("--inclination-bias", s.inclination_bias_deg, "1σ of the inclination bias, deg")->group(g)->capture_default_str()->check(non_negative());
  app.add_option("--depth-scale", s.depth_scale, "1σ of the depth scale error (relative)")->group(g)->capture_default_str()->check(non_negative());
  app.add_option("--azimuth-noise", s.azimuth_noise_deg, "1σ azimuth noise per station, deg")->group(g)->capture_default_str()->check(non_negative());
  app.add_option("--inclination-noise", s.inclination_noise_deg, "1σ inclination noise per station, deg")->group(g)->capture_default_str()->check(non_negative());
  app.add_option("--tool-sag", s.tool_sag_deg, "1σ of the housing's sag in the hole (× sin I, one draw per bore), deg")->group(g)->capture_default_str()->check(non_negative());
  app.add_option("--tool-misalignment", s.tool_misalignment_deg, "1σ of the housing's tilt in the hole per station, deg")->group(g)->capture_default_str()->check(non_negative());
  app.add_option("--md-error", s.md_sigma_m, "1σ of each station's md error, m")->group(g)->capture_default_str()->check(non_negative());
}

/// The bore's options: the crossing's design, its BHA and its site.
void add_bore_options(CLI::App& app, BoreArgs& b) {
  const char* g = "Bore (an HDD crossing surveyed by the unit)";
  BoreSpec& bs = b.spec;
  app.add_option("--bore", b.bore, "also write survey stations along a crossing (CSV: station, md_m, triads)")->group(g);
  app.add_option("--bore-truth", b.bore_truth, "their truth (JSON: tie-on and per station md, angles, north, east, TVD)")->group(g);
  app.add_option("--bha", b.bha, "the BHA's geometry (JSON, hddcal.bha.v1): its steel ends interfere")->group(g);
  app.add_option("--poles", b.poles, "the BHA's pole strengths, nT·m², behind then ahead (those it has)")
      ->group(g)->delimiter(',');
  app.add_option("--cross-axial", b.cross, "a constant cross-axial field per magnetometer: Y1,Z1[,Y2,Z2...] nT")
      ->group(g)->delimiter(',');
  add_site_options(app, b.site, false);
  app.add_option("--reference-out", b.reference_out,
                 "with --site: the model's reference (JSON); the local field is drawn within its σ")->group(g);
  app.add_option("--heading", bs.heading_deg, "the crossing's magnetic azimuth, deg")->group(g)->capture_default_str();
  app.add_option("--declination", bs.declination_deg, "the site's declination, deg (true = magnetic + this)")->group(g)->capture_default_str();
  app.add_option("--length", bs.length_m, "horizontal length entry → exit, m")->group(g)->capture_default_str()->check(positive());
  app.add_option("--depth", bs.depth_m, "depth of the level run, m")->group(g)->capture_default_str()->check(positive());
  app.add_option("--entry-angle", bs.entry_deg, "entry angle below the horizontal, deg")->group(g)->capture_default_str()->check(positive());
  app.add_option("--exit-angle", bs.exit_deg, "exit angle above the horizontal, deg")->group(g)->capture_default_str()->check(positive());
  app.add_option("--radius", bs.radius_m, "radius of the bends, m")->group(g)->capture_default_str()->check(positive());
  app.add_option("--spacing", bs.spacing_m, "station spacing along the bore, m")->group(g)->capture_default_str()->check(positive());
}

/// The tracking logs' options.
void add_tracking_log_options(CLI::App& app, std::string& log, std::string& truth, TrackingLogSpec& tl, bool& asynchronous) {
  const char* g = "Tracking logs";
  app.add_option("--tracking-log", log, "also write raw tracking logs of the unit (CSV, formats.md)")->group(g);
  app.add_option("--tracking-truth", truth, "their truth (JSON: epochs with the coil's position)")->group(g);
  app.add_option("--epochs", tl.placement.epochs, "epochs of the tracking log")->group(g)->capture_default_str()->check(at_least(1));
  app.add_flag("--async", asynchronous, "no coil_state column; the coil off its nominal frequency at a random phase and polarity")->group(g);
  app.add_option("--coil-frequency", tl.coil_frequency_hz, "the coil's square wave, Hz")->group(g)->capture_default_str()->check(positive());
  app.add_option("--min-range", tl.placement.min_range_m, "nearest coil, m")->group(g)->capture_default_str()->check(positive());
  app.add_option("--max-range", tl.placement.max_range_m, "farthest coil, m")->group(g)->capture_default_str()->check(positive());
  app.add_option("--mains-nT", tl.mains_nT, "mains interference amplitude, nT")->group(g)->capture_default_str()->check(non_negative());
}

struct StormArgs {
  std::string file, start;
  std::vector<double> site;  ///< LAT,LON (deg)
  StormSpec spec;
};

void add_storm_options(CLI::App& app, StormArgs& s) {
  const char* g = "Storm (a synthetic geomagnetic storm as a base station's record, docs/site-field.md)";
  app.add_option("--storm", s.file, "write a base station's record of a synthetic storm (IAGA-2002, minute values) for "
                                    "--base-station, --job-base-station, calibrate/job --base-station")->group(g);
  app.add_option("--storm-start", s.start, "the record's first sample, UTC (ISO 8601; default 2014-11-01T00:00:00Z)")->group(g);
  app.add_option("--storm-hours", s.spec.hours, "the record's length, h")->group(g)->capture_default_str()->check(CLI::Range(0.1, 744.0));
  app.add_option("--storm-onset", s.spec.onset_h, "the sudden commencement, h after the start")->group(g)->capture_default_str();
  app.add_option("--storm-dst", s.spec.dst_nT, "the main phase's depression of the horizontal field (Dst), nT (≤ 0)")
      ->group(g)->capture_default_str()->check(CLI::Range(-2000.0, 0.0));
  app.add_option("--storm-disturbance", s.spec.disturbance_nT, "1σ of the disturbance on top (north), nT")
      ->group(g)->capture_default_str()->check(non_negative());
  app.add_option("--storm-site", s.site, "the station's LAT,LON, deg (east +): local noon for the quiet day's variation")
      ->group(g)->delimiter(',')->expected(2);
}

struct JobArgs {
  std::string dir, start;
  std::optional<double> heading;
  std::optional<double> drill_s;  ///< --job-drill: seconds between stations
  JobSimSpec spec;
};

void add_job_options(CLI::App& app, JobArgs& j) {
  const char* g = "Job (a whole crossing of raw recordings for hddcal job: a random unit, site, heading and BHA)";
  app.add_option("--job", j.dir, "write DIR/job.json, the unit's procedure, the stations, the BHA, the coils' tracking logs "
                                 "and truth.json")->group(g);
  app.add_option("--job-poles", j.spec.poles, "the BHA's poles: 0, 1 (behind), 2 (behind and ahead); default drawn")
      ->group(g)->check(CLI::Range(0, 2));
  app.add_option("--job-heading", j.heading, "the crossing's true heading, deg; default drawn")->group(g);
  app.add_option("--job-length", j.spec.length_m, "horizontal length entry → exit, m")->group(g)->capture_default_str()->check(positive());
  app.add_option("--job-coil-every", j.spec.coil_spacing_m, "a surface coil every this many m of md (0: none)")
      ->group(g)->capture_default_str()->check(non_negative());
  app.add_option("--job-base-station", j.spec.base_station_files,
                 "the field varies while drilling as this base station's record (IAGA-2002, FILE,FILE) does; copied into "
                 "the job (JOB.json base_station), the stations timed from --job-start every --job-station-interval")
      ->delimiter(',')->group(g);
  app.add_option("--job-start", j.start, "--job-base-station: the shots' time, UTC (ISO 8601; default 2014-11-02T14:00:00Z)")
      ->group(g);
  app.add_option("--job-station-interval", j.spec.station_interval_s, "--job-base-station: seconds between stations")
      ->check(CLI::Range(1.0, 86400.0))->capture_default_str()->group(g);
  app.add_flag("--job-reference-shots", j.spec.reference_shots,
               "also the unit's reference shots near the entry (shots.csv, JOB.json reference_shots: the site's own "
               "declination in place of the model's)")
      ->group(g);
  app.add_option("--job-tool-sag", j.spec.tool_sag_deg, "1σ of the housing's sag in the hole (× sin I, one draw), deg")
      ->group(g)->capture_default_str()->check(CLI::Range(0.0, 5.0));
  app.add_option("--job-tool-misalignment", j.spec.tool_misalignment_deg, "1σ of the housing's tilt in the hole per station, deg")
      ->group(g)->capture_default_str()->check(CLI::Range(0.0, 5.0));
  app.add_option("--job-md-stretch", j.spec.md_stretch, "the recorded md's stretch (relative, e.g. 5e-4)")
      ->group(g)->capture_default_str()->check(CLI::Range(-0.01, 0.01));
  app.add_option("--job-md-error", j.spec.md_sigma_m, "1σ of each station's recorded md error, m")
      ->group(g)->capture_default_str()->check(CLI::Range(0.0, 1.0));
  app.add_option("--job-drill", j.drill_s,
                 "write the job as it is drilled: the stations appended one by one this many seconds apart, each "
                 "coil's log once the bore has passed it (for steer; Ctrl-C stops, the folder as drilled so far)")
      ->group(g)->check(CLI::Range(0.0, 3600.0));
}

/// The job drilled into DIR: every file but the stations' rows and the coils' logs at once, then
/// a station every `seconds`, each coil's log once the bore has passed its md.
int drill_job(const SimulatedJob& job, const std::filesystem::path& dir, double seconds) {
  std::vector<std::pair<std::filesystem::path, std::string>> now;
  std::string rows;
  std::vector<std::pair<double, std::pair<std::filesystem::path, std::string>>> logs;  // md, file
  for (const auto& [name, text] : job.files) {
    if (name == "stations.csv") rows = text;
    else if (name.ends_with(".tracklog.csv")) {
      double md = 0.0;
      for (const auto& c : job.job.coils)
        if (c.log.filename() == name) md = c.md_m;
      logs.push_back({md, {dir / name, text}});
    } else {
      now.emplace_back(dir / name, text);
    }
  }
  std::filesystem::create_directories(dir);
  const std::size_t header = rows.find('\n') + 1;
  now.emplace_back(dir / "stations.csv", rows.substr(0, header));
  write_files_atomic(now);
  std::size_t at = header, k = 0;
  const std::size_t n = job.truth.stations.size();
  while (at < rows.size()) {
    throw_if_interrupted();
    const std::size_t end = rows.find('\n', at) + 1;
    {
      std::ofstream out(dir / "stations.csv", std::ios::app | std::ios::binary);
      out << rows.substr(at, end - at);
    }
    at = end;
    const double md = job.truth.stations[std::min(k, n - 1)].md_recorded_m;
    for (auto& [coil_md, file] : logs)
      if (!file.first.empty() && coil_md <= md + 1e-3) {
        write_file_atomic(file.first, file.second);
        fmt::print("  coil log {} (md {:.1f} m)\n", file.first.filename().string(), coil_md);
        file.first.clear();
      }
    fmt::print("station {} of {}: md {:.2f} m\n", ++k, n, md);
    std::fflush(stdout);
    for (double waited = 0; waited < seconds && !interrupted(); waited += 0.05)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return 0;
}

/// `simulate --job DIR`: the job's files in DIR (created), all or none.
int run_job_simulation(const JobArgs& j, std::uint64_t seed) {
  JobSimSpec spec = j.spec;
  spec.seed = seed;
  spec.heading_true_deg = j.heading;
  if (!j.start.empty()) spec.start_utc_s = parse_iso_utc(j.start);
  const SimulatedJob job = simulate_job(spec);
  throw_if_interrupted();
  if (j.drill_s) return drill_job(job, j.dir, *j.drill_s);
  write_simulated_job(job, j.dir);
  fmt::print("job: {} stations, {} coils, declination {:.3f}°, {} poles -> {}\n", job.truth.stations.size(),
             job.job.coils.size(), job.truth.declination_deg, job.truth.poles_nT_m2.size(),
             j.dir);
  return 0;
}

struct SimulateArgs {
  std::string output, truth, log, preset = "paper", tracking_log, tracking_truth;
  JobArgs job;
  StormArgs storm;
  BoreArgs bore;
  CrossingArgs crossing;
  ThermalArgs thermal;
  LogSpec log_spec;
  TrackingLogSpec tl;
  bool asynchronous = false;
  std::uint64_t seed = 1;
  std::optional<std::uint64_t> unit_seed;
  std::vector<std::string> turns;  ///< NAME,AZ,PITCH,ROLL (deg): the unit moved
  std::vector<std::string> base_station;  ///< IAGA-2002 files: the field's variation during the procedure
  std::string start;                      ///< the procedure's first step (ISO 8601, UTC)
  std::string shots;                      ///< reference shots to write (CSV)
  ReferenceShotsSpec shots_spec;
  int steel_spot = 0;                     ///< 1-based; 0: none
  SimulationSpec spec;
};

/// The unit of the arguments: the preset's triads under the conditions given.
SimulationSpec unit_of(const SimulateArgs& a) {
  SimulationSpec unit = a.spec;
  unit.triads = simulation_preset(preset_from_string(a.preset), a.unit_seed.value_or(a.seed)).triads;
  unit.seed = a.seed;
  for (const std::string& t : a.turns) {
    // NAME,AZ,PITCH,ROLL
    std::vector<std::string> f;
    for (std::size_t at = 0; at <= t.size();) {
      const std::size_t end = std::min(t.find(',', at), t.size());
      f.push_back(t.substr(at, end - at));
      at = end + 1;
    }
    Eigen::Vector3d d;
    try {
      if (f.size() != 4) throw std::invalid_argument("count");
      for (int i = 0; i < 3; ++i) d[i] = std::stod(f[static_cast<std::size_t>(i + 1)]);
    } catch (const std::exception&) {
      throw ArgumentError(fmt::format("--turn: '{}' is not NAME,AZ,PITCH,ROLL (deg, e.g. mag1,0,0.2,0)", excerpt(t)));
    }
    turn_triad(unit, f[0], d);
  }
  return unit;
}

/// Refuses every option given that none of the modes asked for uses ("--site does nothing with
/// --crossing alone: it uses the bore's design, ..."), as the rest of the CLI does: an option
/// taken and ignored would make a simulation that is not the one asked for.
void refuse_unused_by_modes(const CLI::App& app, const SimulateArgs& a) {
  const bool procedure = !a.output.empty(), bore = !a.bore.bore.empty(), crossing = !a.crossing.prefix.empty(),
             thermal = !a.thermal.prefix.empty(), tracking = !a.tracking_log.empty(), job = !a.job.dir.empty();
  const bool intersect = !a.crossing.intersect.empty();
  // Which modes use an option, by its group (and, in the bore's group, the design's options
  // that the crossing uses too).
  static const std::vector<std::string> design{"--heading", "--declination", "--length", "--depth",
                                               "--entry-angle", "--exit-angle", "--radius", "--spacing"};
  const std::string active = fmt::format("{}{}{}{}{}{}{}", procedure ? " -o" : "", bore ? " --bore" : "",
                                         crossing ? " --crossing" : "", thermal ? " --thermal" : "",
                                         tracking ? " --tracking-log" : "", job ? " --job" : "",
                                         a.storm.file.empty() ? "" : " --storm");
  for (const CLI::Option* o : app.get_options()) {
    if (o->count() == 0) continue;
    const std::string group = o->get_group(), name = o->get_name();
    bool used = true;
    if (group.starts_with("Crossing")) used = crossing || intersect;
    else if (group.starts_with("Thermal")) used = thermal;
    else if (group.starts_with("Job")) used = job;
    else if (group.starts_with("Storm")) used = !a.storm.file.empty();
    else if (group.starts_with("Tracking")) used = tracking;
    else if (group.starts_with("Procedure conditions") || name == "--preset") used = procedure || bore || thermal || tracking;
    else if (group.starts_with("Procedure times") || group.starts_with("Reference shots")) used = procedure;
    else if (group.starts_with("Bore"))
      used = bore || ((crossing || intersect) && std::find(design.begin(), design.end(), name) != design.end());
    else if (group.starts_with("Reference")) used = bore;
    if (name == "--log-rate") used = !a.log.empty();
    if (!used)
      throw ArgumentError(fmt::format("{} does nothing with{}: no mode asked for uses it", name, active));
  }
  // With a site the declination is the model's, drawn within its σ.
  if (bore && a.bore.site.given() && app.get_option("--declination")->count() > 0)
    throw ArgumentError("--declination does nothing with --site: the site's declination is the model's, drawn within its σ");
}

/// `simulate` without -o: --crossing and/or --thermal alone.
int run_without_procedure(const SimulateArgs& args) {
  const SimulateArgs* a = &args;
  if (!a->storm.file.empty()) {
    if (!a->job.dir.empty() || !a->crossing.prefix.empty() || !a->crossing.intersect.empty() || !a->thermal.prefix.empty())
      throw ArgumentError("--storm: a record of its own (not with --job, --crossing, --intersect or --thermal)");
    StormSpec spec = a->storm.spec;
    spec.seed = a->seed;
    if (!a->storm.start.empty()) spec.start_utc_s = parse_iso_utc(a->storm.start);
    if (!a->storm.site.empty()) spec.latitude_deg = a->storm.site[0], spec.longitude_deg = a->storm.site[1];
    check_outputs({}, {a->storm.file});
    write_outputs({{a->storm.file, iaga2002_text(synthetic_storm(spec))}});
    return 0;
  }
  if (!a->job.dir.empty()) {
    if (!a->crossing.prefix.empty() || !a->crossing.intersect.empty() || !a->thermal.prefix.empty())
      throw ArgumentError("--job: a job of its own (not with --crossing, --intersect or --thermal)");
    refuse_unused({{"--truth", !a->truth.empty()}, {"--log", !a->log.empty()}, {"--tracking-log", !a->tracking_log.empty()},
                   {"--bore", !a->bore.bore.empty()}},
                  "with --job");
    return run_job_simulation(a->job, a->seed);
  }
  if (a->crossing.prefix.empty() && a->crossing.intersect.empty() && a->thermal.prefix.empty())
    throw ArgumentError("give -o PROCEDURE.csv (or --crossing PREFIX, --intersect PREFIX, --thermal PREFIX, --job DIR or --storm FILE)");
  refuse_unused({{"--truth", !a->truth.empty()}, {"--log", !a->log.empty()}, {"--tracking-log", !a->tracking_log.empty()},
                 {"--bore", !a->bore.bore.empty()}},
                "without -o");
  return run_prefixes(a->crossing, a->bore.spec, a->thermal, unit_of(*a), a->seed);
}

/// The steps' times and the field's variation of the arguments: `base` holds the record
/// `spec` points to.
void set_procedure_times(const SimulateArgs& a, SimulationSpec& spec, std::optional<BaseStationRecord>& base) {
  if (!a.base_station.empty()) {
    base = read_iaga2002_files(std::vector<std::filesystem::path>(a.base_station.begin(), a.base_station.end()));
    spec.field_variation = &*base;
    if (a.start.empty()) spec.start_utc_s = base->time_s.front();
  }
  if (!a.start.empty()) spec.start_utc_s = parse_iso_utc(a.start);
  if ((base || !a.start.empty()) && !(spec.step_interval_s > 0)) spec.step_interval_s = 60.0;
}

/// Reference shots of the procedure's unit (-o).
void add_shots_options(CLI::App& app, SimulateArgs& a) {
  const char* g = "Reference shots (the same unit on a staked line: reference --shots, docs/site-field.md)";
  app.add_option("--reference-shots", a.shots, "also write the unit's reference shots (CSV: station, direction, triads)")->group(g);
  app.add_option("--shots-line", a.shots_spec.line_azimuth_deg, "the line's true azimuth, deg")
      ->check(CLI::Range(0.0, 360.0))->capture_default_str()->group(g);
  app.add_option("--shots-declination", a.shots_spec.declination_deg, "the site's true declination, deg east")
      ->check(CLI::Range(-180.0, 180.0))->capture_default_str()->group(g);
  app.add_option("--shots-spots", a.shots_spec.spots, "spots along the line")->check(CLI::Range(1, 1000))->capture_default_str()->group(g);
  app.add_option("--steel-spot", a.steel_spot, "this spot (from 1) lies over steel: +400 nT, its declination turned 1°")
      ->check(CLI::Range(1, 1000))->group(g);
}

/// The procedure's times and the field's variation during it (-o).
void add_procedure_time_options(CLI::App& app, SimulateArgs& args) {
  SimulateArgs* a = &args;
  const char* times = "Procedure times (the field's variation during the procedure, docs/site-field.md)";
  app.add_option("--step-interval", a->spec.step_interval_s,
                 "seconds from one step to the next: each step's time_utc written (default with --start or "
                 "--base-station: 60)")
      ->check(CLI::Range(0.1, 86400.0))->group(times);
  app.add_option("--start", a->start, "the first step's time in UTC (ISO 8601; default: the base station's first sample)")
      ->group(times);
  app.add_option("--base-station", a->base_station,
                 "the field varies as this base station's record does (IAGA-2002, FILE,FILE for several days), turned "
                 "to the table by --field-declination; calibrate --base-station with the same file removes it")
      ->delimiter(',')->group(times);
  app.add_option("--field-declination", a->spec.declination_deg,
                 "--base-station: the site's declination, deg east (the table's x axis points magnetic West)")
      ->check(CLI::Range(-180.0, 180.0))->capture_default_str()->group(times);
}

}  // namespace

Action add_simulate(CLI::App& app) {
  auto a = std::make_shared<SimulateArgs>();
  app.add_option("-o,--output", a->output, "procedure recording to write (CSV); or --crossing alone");
  app.add_option("--truth", a->truth, "truth to write (JSON)");
  app.add_option("--preset", a->preset, "unit: paper (Table 1), random (±3°), aligned")
      ->check(CLI::IsMember({"paper", "random", "aligned"}))
      ->capture_default_str();
  app.add_option("--seed", a->seed, "random seed")->capture_default_str();
  app.add_option("--unit-seed", a->unit_seed,
                 "draw the unit (its misalignments and offsets) from this seed, the procedure from --seed: the same unit "
                 "calibrated again (default: --seed)");
  app.add_option("--turn", a->turns, "the unit moved: NAME,AZ,PITCH,ROLL degrees added to a triad's misalignment (repeatable)");
  add_condition_options(app, a->spec);
  add_procedure_time_options(app, *a);
  add_shots_options(app, *a);
  app.add_option("--log", a->log, "also write the procedure as a continuous log (CSV, time_s, label, triads)");
  app.add_option("--log-rate", a->log_spec.rate_hz, "log sampling rate, Hz")->capture_default_str()->check(CLI::Range(1.0, 10000.0));
  add_tracking_log_options(app, a->tracking_log, a->tracking_truth, a->tl, a->asynchronous);
  add_bore_options(app, a->bore);
  add_crossing_options(app, a->crossing);
  add_thermal_options(app, a->thermal);
  add_job_options(app, a->job);
  add_storm_options(app, a->storm);
  return [a, &app]() {
    refuse_unused_by_modes(app, *a);
    if (a->output.empty()) return run_without_procedure(*a);
    if (!a->job.dir.empty()) throw ArgumentError("--job: a job of its own (not with -o)");
    if (!a->storm.file.empty()) throw ArgumentError("--storm: a record of its own (not with -o: give it to --base-station)");
    check_outputs({a->bore.bha}, {a->output, a->truth, a->shots, a->log, a->tracking_log, a->tracking_truth, a->bore.bore,
                                  a->bore.bore_truth, a->bore.reference_out});
    if (a->tracking_log.empty()) refuse_unused({{"--tracking-truth", !a->tracking_truth.empty()}}, "without --tracking-log");
    if (a->bore.bore.empty())
      refuse_unused({{"--bore-truth", !a->bore.bore_truth.empty()}, {"--bha", !a->bore.bha.empty()},
                     {"--site", a->bore.site.given()}, {"--reference-out", !a->bore.reference_out.empty()}},
                    "without --bore");
    if (a->tl.placement.min_range_m > a->tl.placement.max_range_m)
      throw ArgumentError("--min-range must not exceed --max-range");
    SimulationSpec spec = unit_of(*a);
    std::optional<BaseStationRecord> base;
    set_procedure_times(*a, spec, base);
    const Simulation sim = simulate_procedure(spec);
    const std::string csv = recording_to_csv(sim.recording);
    const std::string truth = truth_to_json(sim);
    std::vector<std::pair<std::filesystem::path, std::string>> files{{a->output, csv}};
    if (!a->truth.empty()) files.emplace_back(a->truth, truth);
    if (!a->log.empty()) files.emplace_back(a->log, simulate_log(spec, a->log_spec).csv);
    if (!a->tracking_log.empty()) {
      TrackingLogSpec tl = a->tl;
      tl.synchronous = !a->asynchronous;
      tl.placement.seed = a->seed + 1;
      const SimulatedTrackingLog sl = simulate_tracking_log(spec, tl);
      files.emplace_back(a->tracking_log, sl.csv);
      if (!a->tracking_truth.empty()) files.emplace_back(a->tracking_truth, sl.truth_json);
    }
    if (!a->bore.bore.empty()) {
      const SimulatedBore sb = simulate_bore(spec, bore_spec_of(a->bore, a->seed + 2, files));
      files.emplace_back(a->bore.bore, sb.stations_csv);
      if (!a->bore.bore_truth.empty()) files.emplace_back(a->bore.bore_truth, sb.truth_json);
    }
    if (!a->crossing.prefix.empty() || !a->crossing.intersect.empty()) crossing_files(a->crossing, a->bore.spec, a->seed + 3, files);
    if (!a->thermal.prefix.empty()) thermal_files(a->thermal, spec, a->seed + 4, files);
    if (!a->shots.empty()) {
      ReferenceShotsSpec shots = a->shots_spec;
      shots.steel_spot = a->steel_spot - 1, shots.seed = a->seed + 5;
      files.emplace_back(a->shots, simulate_reference_shots(spec, shots).csv);
    }
    write_outputs(files);
    return 0;
  };
}

}  // namespace hddcal::cli
