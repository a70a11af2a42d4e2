// The crossing as one job (job/job.hpp) on simulated jobs of raw recordings (simulate_job):
// the fused path against the simulator's truth, and the refusals of inputs that disagree.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <utility>

#include <atomic>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/bha_json.hpp"
#include "hddcal/io/job_spec.hpp"
#include "hddcal/core/calendar_date.hpp"
#include "hddcal/io/path_fixes.hpp"
#include "hddcal/io/procedure_reader.hpp"
#include "hddcal/job/job.hpp"
#include "hddcal/output/job_report.hpp"
#include "hddcal/simulation/job_simulation.hpp"

namespace hddcal {
namespace {

/// A simulated job written to a folder of its own, removed at the end.
struct JobFolder {
  std::filesystem::path dir;
  SimulatedJob sim;
  explicit JobFolder(const JobSimSpec& spec, const std::string& tag = "")
      : dir(std::filesystem::temp_directory_path() /
            ("hddcal_job_" + std::to_string(::getpid()) + "_" + std::to_string(spec.seed) + tag)),
        sim(simulate_job(spec)) {
    std::filesystem::remove_all(dir);
    write_simulated_job(sim, dir);
  }
  ~JobFolder() { std::filesystem::remove_all(dir); }
  JobSpec spec() const { return read_job_spec(dir / "job.json"); }
  void write(const std::string& name, const std::string& text) const { std::ofstream(dir / name) << text; }
  std::string read(const std::string& name) const {
    std::ifstream in(dir / name);
    return {std::istreambuf_iterator<char>(in), {}};
  }
};

JobSimSpec seeded(std::uint64_t seed, int poles = -1) {
  JobSimSpec s;
  s.seed = seed;
  s.poles = poles;
  return s;
}

/// Per station of a job's path against the truth: horizontal error (m), |TVD error| (m), the
/// squared Mahalanobis norm of the error in the bore's cross-section (2 dof), and the survey
/// alone's horizontal error.
struct StationErrors {
  std::vector<double> horizontal, tvd, cross_m2, survey_horizontal;
  std::array<int, 3> inside_1d{0, 0, 0};  ///< along, lateral, vertical: within 1.96σ
  double d2 = 0;                          ///< the sum of the 3-D squared normalised errors
};

void add_errors(const JobResult& r, const JobTruth& truth, StationErrors& e) {
  // The path's stations: those that pass their checks (a station failing is left out), each
  // with its row of the survey.
  ASSERT_EQ(r.station_rows.size(), r.stations.size());
  ASSERT_GE(static_cast<double>(r.stations.size()), 0.95 * static_cast<double>(truth.stations.size()));  // a few may fail their checks
  for (std::size_t i = 0; i < r.stations.size(); ++i) {
    const BoreTruthStation& truth_i = truth.stations[r.station_rows[i]];
    const Eigen::Vector3d d = r.path.position_N()[i] - truth_i.position_N;
    const Eigen::Vector3d ds = r.path.survey.position_N[i] - truth_i.position_N;
    const double inc = r.stations[i].inclination_rad, az = r.stations[i].azimuth_rad;
    const Eigen::Vector3d t(std::sin(inc) * std::cos(az), std::sin(inc) * std::sin(az), std::cos(inc));
    const Eigen::Vector3d u = t.cross(Eigen::Vector3d::UnitZ()).normalized(), v = t.cross(u);
    Eigen::Matrix<double, 2, 3> P;
    P << u.transpose(), v.transpose();
    const Eigen::Vector2d e2 = P * d;
    const Eigen::Matrix2d C2 = P * r.path.covariance_N()[i] * P.transpose();
    e.horizontal.push_back(d.head<2>().norm());
    e.survey_horizontal.push_back(ds.head<2>().norm());
    e.tvd.push_back(std::abs(d.z()));
    e.cross_m2.push_back(e2.dot(C2.ldlt().solve(e2)));
    const Eigen::Matrix3d& C = r.path.covariance_N()[i];
    const Eigen::Vector3d lateral = Eigen::Vector3d(-std::sin(az), std::cos(az), 0.0), up = t.cross(lateral).normalized();
    const std::array<Eigen::Vector3d, 3> axes{t, lateral, up};
    for (std::size_t a = 0; a < 3; ++a)
      e.inside_1d[a] += std::abs(axes[a].dot(d)) <= 1.959964 * std::sqrt(axes[a].dot(C * axes[a]));
    e.d2 += d.dot(C.ldlt().solve(d));
  }
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::floor(p * static_cast<double>(v.size() - 1)))];
}

TEST(JobSpec, RoundTripsThroughItsWriter) {
  const JobFolder f(seeded(5, 2));
  const JobSpec a = f.spec();
  // The writer's text read back is the same job, and written again the same text.
  const std::string text = job_spec_to_json(a, f.dir);
  EXPECT_EQ(text, f.read("job.json"));
  const JobSpec b = parse_job_spec(text, "again", f.dir);
  ASSERT_EQ(b.coils.size(), a.coils.size());
  for (std::size_t c = 0; c < a.coils.size(); ++c) {
    EXPECT_EQ(b.coils[c].log, a.coils[c].log);
    EXPECT_EQ(b.coils[c].position_N, a.coils[c].position_N);  // full precision: exactly
    EXPECT_EQ(b.coils[c].md_m, a.coils[c].md_m);
  }
  EXPECT_EQ(b.tie_on.station.azimuth_rad, a.tie_on.station.azimuth_rad);
  EXPECT_EQ(b.stations, f.dir / "stations.csv");
  // The BHA's file round-trips too.
  const BhaGeometry g = read_bha(a.bha);
  EXPECT_EQ(bha_to_json(g), f.read("bha.json"));
}

// The field's keys (docs/site-field.md): reference_shots, a list of base station files and
// start_utc read, written and read back the same; a start that is not UTC refused at its key.
TEST(JobSpec, TheFieldsKeysRoundTrip) {
  JobSimSpec spec = seeded(6);
  spec.reference_shots = true;
  const std::filesystem::path iaga = std::filesystem::path(HDDCAL_TEST_DATA) / "geomag" / "iaga2002";
  spec.base_station_files = {iaga / "bou20141101vmin.min", iaga / "bou20141102vmin.min"};
  const JobFolder f(spec, "keys");
  JobSpec a = f.spec();
  a.start_utc_s = parse_iso_utc("2014-11-02T14:00:00Z");
  const JobSpec b = parse_job_spec(job_spec_to_json(a, f.dir), "again", f.dir);
  ASSERT_TRUE(b.reference_shots);
  EXPECT_EQ(b.reference_shots->shots, f.dir / "shots.csv");
  EXPECT_EQ(b.reference_shots->line_azimuth_deg, a.reference_shots->line_azimuth_deg);
  ASSERT_EQ(b.base_station.size(), 2u);
  EXPECT_EQ(b.base_station[1], f.dir / "base-2.min");
  ASSERT_TRUE(b.start_utc_s);
  EXPECT_DOUBLE_EQ(*b.start_utc_s, *a.start_utc_s);
  // The as-built's key: the CRS, an entry on the grid, the formats asked.
  a.as_built = JobAsBuilt{"EPSG:32631", Eigen::Vector3d(612345.5, 5712345.25, 12.5), {"geojson", "dxf"}};
  const JobSpec c = parse_job_spec(job_spec_to_json(a, f.dir), "again", f.dir);
  ASSERT_TRUE(c.as_built);
  EXPECT_EQ(c.as_built->crs, "EPSG:32631");
  ASSERT_TRUE(c.as_built->entry);
  EXPECT_EQ(*c.as_built->entry, *a.as_built->entry);
  EXPECT_EQ(c.as_built->formats, (std::vector<std::string>{"geojson", "dxf"}));
  a.as_built.reset();
  std::string text = job_spec_to_json(a, f.dir);
  text.replace(text.find("14:00:00.000Z"), 13, "14:00:00+01:00");
  try {
    parse_job_spec(text, "job.json", f.dir);
    ADD_FAILURE() << "a start not in UTC was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("start_utc"), std::string::npos) << e.what();
  }
}

TEST(JobSpec, RefusesWhatAJobCannotBe) {
  const std::string base = R"({"format": "hddcal.job.v1", "procedure": "p.csv", "site": {"latitude_deg": 51,
    "longitude_deg": 4, "date": "2026-05-10"}, "stations": "s.csv", "tie_on": {"md_m": 0, "inclination_deg": 78,
    "azimuth_deg": 90, "north_m": 0, "east_m": 0, "tvd_m": 0})";
  EXPECT_NO_THROW(parse_job_spec(base + "}", "j", "/x"));
  const auto refused = [&](const std::string& extra, const std::string& words) {
    try {
      parse_job_spec(base + extra + "}", "j", "/x");
      ADD_FAILURE() << "taken: " << extra;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  refused(R"(, "calibration": "c.json")", "one of the two");
  refused(R"(, "as_built": {"crs": "EPSG:32631", "formats": ["shp"]})", "as_built.formats[0]");
  refused(R"(, "as_built": {"crs": "EPSG:32631", "entry": {"easting": 1, "northing": 2}})", "elevation_m");
  refused(R"(, "as_built": {"crs": "EPSG:32631", "grid": 1})", "grid");
  refused(R"(, "reference": "r.json")", "one of the two");
  refused(R"(, "interference": "strong")", "none of auto");
  refused(R"(, "coils": [{"log": "c.csv", "md_m": -3, "position_m": [0,0,0], "moment_Am2": [0,0,-1]}])", "coils[0].md_m");
  refused(R"(, "coils": [{"log": "c.csv", "md_m": 3, "position_m": [0,0], "moment_Am2": [0,0,-1]}])", "coils[0].position_m");
  refused(R"(, "coils": [{"log": "c.csv", "md_m": 3, "position_m": [0,0,0], "moment_Am2": [0,0,0]}])", "moment_Am2");
}

// The acceptance of the job: over simulated jobs (random sites, headings, units with up to 3°
// misalignment, BHAs of 0–2 poles at 100–800 nT, coils every 150 m) that carry the tool in the
// hole as drilled (the housing's sag σ 0.2° × sin I, its tilt per station 0.05–0.1°, the md
// stretched 0.02–0.1 % and off by 1–3 cm per station), the fused path's horizontal error has a
// median ≤ 0.05 m and a 95th percentile ≤ 0.15 m, TVD within 0.5 m everywhere; its 95 % region
// in the bore's cross-section and its 95 % intervals along the hole, laterally and vertically
// each hold 85–99.5 % of the stations, the mean 3-D squared normalised error within 0.75–1.25 of
// its expected 3; the survey alone is metres off. More seeds in scripts/results.py.
TEST(Job, FusedPathOfSimulatedJobsIsRightWithAnHonestRegion) {
  StationErrors e;
  for (std::uint64_t seed = 1; seed <= 16; ++seed) {
    JobSimSpec spec = seeded(seed);
    const double u = static_cast<double>(seed - 1) / 15.0;  // the magnitudes across their ranges
    spec.tool_sag_deg = 0.2;
    spec.tool_misalignment_deg = 0.05 + 0.05 * u;
    spec.md_stretch = 2e-4 + 8e-4 * (1 - u);
    spec.md_sigma_m = 0.01 + 0.02 * u;
    const JobFolder f(spec);
    const JobResult r = run_job(f.spec());
    ASSERT_TRUE(r.path.fused);
    EXPECT_EQ(r.path.fused->used, static_cast<int>(r.fixes.size())) << "seed " << seed;  // no good fix left out
    add_errors(r, f.sim.truth, e);
  }
  const double n = static_cast<double>(e.cross_m2.size());
  const double inside = static_cast<double>(std::count_if(e.cross_m2.begin(), e.cross_m2.end(),
                                                          [](double m2) { return m2 <= 5.991; })) / n;
  std::printf("fused: median %.3f m, p95 %.3f m; 95 %% held: cross-section %.1f %%, along %.1f %%, lateral %.1f %%, "
              "vertical %.1f %%; mean d² %.2f (3)\n",
              percentile(e.horizontal, 0.5), percentile(e.horizontal, 0.95), 100 * inside, 100 * e.inside_1d[0] / n,
              100 * e.inside_1d[1] / n, 100 * e.inside_1d[2] / n, e.d2 / n);
  EXPECT_LE(percentile(e.horizontal, 0.5), 0.05);
  EXPECT_LE(percentile(e.horizontal, 0.95), 0.15);
  EXPECT_LE(*std::max_element(e.tvd.begin(), e.tvd.end()), 0.5);
  EXPECT_GE(inside, 0.85);
  EXPECT_LE(inside, 0.995);
  for (int a = 0; a < 3; ++a) {
    EXPECT_GE(e.inside_1d[a] / n, 0.85) << a;
    EXPECT_LE(e.inside_1d[a] / n, 0.995) << a;
  }
  EXPECT_GE(e.d2 / n, 0.75 * 3);
  EXPECT_LE(e.d2 / n, 1.25 * 3);
  EXPECT_GE(percentile(e.survey_horizontal, 0.5), 10 * percentile(e.horizontal, 0.5));
}

// Reference shots (docs/site-field.md) on simulated jobs whose site's declination the WMM misses
// by its own σ (drawn). Without errors of the tool in the hole (seeds 100–103), the survey
// alone's horizontal error at the exit falls from metres (the WMM's declination: 8.4 m median
// on seeds 100–105) to within 0.6 m median (measured 0.31 m); with them (the test above's
// magnitudes, whose md stretch alone moves the exit along the hole by up to 1 m), the fused
// path's 95 % region in the cross-section holds 85–99.5 % of the stations (measured 96.0 %), the
// declination's σ now the shots' with the crustal term.
TEST(Job, ReferenceShotsBringTheSurveyAlonesExitWithinAFewDecimetres) {
  StationErrors e;
  std::vector<double> exit_error;
  for (const bool tool : {false, true})
    for (std::uint64_t seed = 100; seed <= 103; ++seed) {
      JobSimSpec spec = seeded(seed);
      spec.reference_shots = true;
      if (tool) {
        const double u = static_cast<double>(seed - 100) / 3.0;
        spec.tool_sag_deg = 0.2, spec.tool_misalignment_deg = 0.05 + 0.05 * u;
        spec.md_stretch = 2e-4 + 8e-4 * (1 - u), spec.md_sigma_m = 0.01 + 0.02 * u;
      }
      const JobFolder f(spec, tool ? "t" : "");
      const JobResult r = run_job(f.spec());
      EXPECT_NE(std::find_if(r.log.begin(), r.log.end(), [](const std::string& l) { return l.starts_with("reference shots:"); }),
                r.log.end());
      StationErrors one;
      add_errors(r, f.sim.truth, tool ? e : one);
      if (!tool) exit_error.push_back(one.survey_horizontal.back());
    }
  const double n = static_cast<double>(e.cross_m2.size());
  const double inside = static_cast<double>(std::count_if(e.cross_m2.begin(), e.cross_m2.end(),
                                                          [](double m2) { return m2 <= 5.991; })) / n;
  std::printf("reference shots: survey alone's exit error median %.2f m; fused 95 %% held %.1f %%\n",
              percentile(exit_error, 0.5), 100 * inside);
  EXPECT_LE(percentile(exit_error, 0.5), 0.6);
  EXPECT_GE(inside, 0.85);
  EXPECT_LE(inside, 0.995);
}

// The field varying while the bore is drilled as Boulder's did on 2014-11-02 from 14 UTC (tens of
// nT, mostly the declination turning), a station every 5 min: with the shots and the base station
// in JOB.json the survey alone's exit error stays within 0.6 m median on seeds 100–102 (measured
// 0.38 m; shots alone on the same jobs 0.67 m median over seeds 100–105, the WMM's 7.9 m), the
// variation removed named in the log; a base station beyond 500 km of the site is refused.
TEST(Job, ABaseStationRemovesTheVariationWhileDrilling) {
  const std::filesystem::path iaga = std::filesystem::path(HDDCAL_TEST_DATA) / "geomag" / "iaga2002";
  std::vector<double> exit_error;
  for (std::uint64_t seed = 100; seed <= 102; ++seed) {
    JobSimSpec spec = seeded(seed);
    spec.reference_shots = true;
    spec.base_station_files = {iaga / "bou20141101vmin.min", iaga / "bou20141102vmin.min"};
    const JobFolder f(spec, "b");
    const JobResult r = run_job(f.spec());
    ASSERT_TRUE(r.base_station_range_nT) << seed;
    EXPECT_GT(*r.base_station_range_nT, 10.0) << seed;
    // The tool model's random declination is what the base station leaves: at least its floor
    // (0.01°), below Rev5's unmeasured 0.1°; DBHR, which it holds, 0 (before the fixes size them).
    ASSERT_TRUE(r.base_station_random_declination_rad) << seed;
    int set = 0;
    bool decr = false, dbhr = false;  // the first of each: the tool model's (the sizing by the fixes notes its own after)
    for (const ToolModelTerm& t : r.model_terms) {
      if (t.code == "DECR" && !std::exchange(decr, true)) {
        ++set;
        EXPECT_NEAR(t.base_magnitude, 0.1, 1e-12);
        EXPECT_NEAR(t.own_magnitude, rad2deg(*r.base_station_random_declination_rad), 1e-9);
        EXPECT_GE(t.own_magnitude, 0.01 - 1e-12);
        EXPECT_LT(t.own_magnitude, 0.1);
      }
      if (t.code == "DBHR" && !std::exchange(dbhr, true)) {
        ++set;
        EXPECT_EQ(t.own_magnitude, 0.0);
      }
    }
    EXPECT_EQ(set, 2) << seed;
    StationErrors one;
    add_errors(r, f.sim.truth, one);
    exit_error.push_back(one.survey_horizontal.back());
  }
  std::printf("shots and base station: survey alone's exit error median %.2f m\n", percentile(exit_error, 0.5));
  EXPECT_LE(percentile(exit_error, 0.5), 0.6);
  JobSimSpec far = seeded(100);
  far.base_station_files = {iaga / "bou20141101vmin.min", iaga / "bou20141102vmin.min"};
  far.site = JobSite{50.08, 14.42, 300.0, "2026-06-01"};  // Prague, 8,500 km from Boulder
  const JobFolder f(far, "far");
  try {
    run_job(f.spec());
    ADD_FAILURE() << "a base station 8,500 km away was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("beyond 500 km"), std::string::npos) << e.what();
  }
}

/// The job as drilled to its first `fraction` of rows: the stations recording cut there (as
/// stations-part.csv) and the coils the bore has reached.
JobSpec drilled_part(const JobFolder& f, double fraction) {
  JobSpec part = f.spec();
  std::istringstream in(f.read("stations.csv"));
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  const std::size_t rows = static_cast<std::size_t>(fraction * static_cast<double>(lines.size() - 1));
  std::string text;
  for (std::size_t k = 0; k <= rows; ++k) text += lines[k] + "\n";
  f.write("stations-part.csv", text);
  part.stations = f.dir / "stations-part.csv";
  const double reached = f.sim.truth.stations[rows - 1].md_m;
  part.coils.erase(std::remove_if(part.coils.begin(), part.coils.end(), [&](const JobCoil& c) { return c.md_m > reached; }),
                   part.coils.end());
  return part;
}

// A job taken on while it is drilled (extend_job): the first 60 % of its stations and the coils
// they reach run as a job, then the rest of the rows and coils taken in with the calibration,
// interference estimate and tool model held. Without new rows the path is the base's to
// rounding; with them the exit lies where the whole job puts it within a fraction of its σ
// (the two differ by the interference estimated from 60 % of the stations or all of them, and
// the course terms sized by fewer fixes), and where the truth is within its 99 % region.
TEST(Job, ExtendedByItsNextRowsAndCoilsItAgreesWithTheWholeJob) {
  const JobFolder f(seeded(3));
  const JobSpec part = drilled_part(f, 0.6), whole = f.spec();
  ASSERT_LT(part.coils.size(), whole.coils.size());
  const JobResult base = run_job(part);
  const std::optional<JobResult> same = extend_job(base, part);
  ASSERT_TRUE(same);
  ASSERT_EQ(same->path.position_N().size(), base.path.position_N().size());
  EXPECT_LT((same->path.position_N().back() - base.path.position_N().back()).norm(), 1e-9);
  const std::optional<JobResult> grown = extend_job(base, whole);
  ASSERT_TRUE(grown);
  const JobResult batch = run_job(whole);
  ASSERT_EQ(grown->stations_log.rows.size(), batch.stations_log.rows.size());
  EXPECT_EQ(grown->stations.size(), batch.stations.size());
  EXPECT_EQ(grown->fixes.size(), batch.fixes.size());
  ASSERT_TRUE(grown->path.fused);
  EXPECT_EQ(grown->path.fused->used, static_cast<int>(grown->fixes.size()));
  const Eigen::Vector3d end = grown->path.position_N().back(), exit = f.sim.truth.stations.back().position_N;
  const Eigen::Matrix3d& C = batch.path.covariance_N().back();
  const Eigen::Vector3d to_batch = end - batch.path.position_N().back();
  EXPECT_LT(to_batch.dot(C.ldlt().solve(to_batch)), 0.5 * 0.5) << to_batch.transpose();  // within 0.5σ
  const Eigen::Vector3d to_truth = end - exit;
  std::printf("extended: to the whole job d %.3f σ (%.4f m), to the truth d² %.2f\n", std::sqrt(to_batch.dot(C.ldlt().solve(to_batch))), to_batch.norm(), to_truth.dot(grown->path.covariance_N().back().ldlt().solve(to_truth)));
  EXPECT_LT(to_truth.dot(grown->path.covariance_N().back().ldlt().solve(to_truth)), 11.34);  // χ²(3) 99 %
  // A row the base surveyed changed: not the base's recording grown.
  std::string text = f.read("stations.csv");
  const std::size_t second = text.find('\n', text.find('\n') + 1) + 1;
  text.replace(text.find(',', text.find(',', second) + 1) + 1, 1, "9");
  f.write("stations-changed.csv", text);
  JobSpec changed = whole;
  changed.stations = f.dir / "stations-changed.csv";
  EXPECT_FALSE(extend_job(base, changed));
}

TEST(Job, AFixThatDisagreesIsLeftOutAndTheRestUsed) {
  const JobFolder f(seeded(7, 1));
  JobSpec job = f.spec();
  job.coils[2].position_N.y() += 3.0;  // a misread stake: 3 m east
  const JobResult r = run_job(job);
  ASSERT_TRUE(r.path.fused);
  const std::vector<FixVerdict> v = job_fix_verdicts(r);
  ASSERT_EQ(v.size(), job.coils.size());
  for (std::size_t c = 0; c < v.size(); ++c) EXPECT_EQ(v[c].used, c != 2) << "coil " << c << ": " << v[c].reason;
  EXPECT_NE(v[2].reason.find("disagrees"), std::string::npos);
  // The rest still pin the path: the fused exit within 0.15 m of the truth.
  EXPECT_LT((r.path.position_N().back() - f.sim.truth.stations.back().position_N).head<2>().norm(), 0.15);
}

TEST(Job, ACoilBeyondTheSurveyIsKeptAndLeftOut) {
  // The last coil's log claimed once more at md 2 km, beyond the last station (1002.5 m).
  const JobFolder f(seeded(15, 0));
  JobSpec job = f.spec();
  job.coils.push_back(job.coils.back());
  job.coils.back().md_m = 2000.0;
  std::string log = f.read(job.coils.back().log.filename().string());
  const std::string md = fmt::format(",{}\n", job.coils[job.coils.size() - 2].md_m);
  for (std::size_t at = log.find(md); at != std::string::npos; at = log.find(md, at)) log.replace(at, md.size(), ",2000\n");
  f.write("far.tracklog.csv", log);
  job.coils.back().log = f.dir / "far.tracklog.csv";
  const JobResult r = run_job(job);
  const std::vector<FixVerdict> v = job_fix_verdicts(r);
  ASSERT_EQ(v.size(), job.coils.size());
  EXPECT_FALSE(v.back().used);
  EXPECT_NE(v.back().reason.find("outside the survey"), std::string::npos) << v.back().reason;
  ASSERT_TRUE(r.path.fused);
  EXPECT_EQ(r.path.fused->used, static_cast<int>(job.coils.size()) - 1);  // the others all used
  // fixes.csv is the fusion's input (what `path --fixes` reproduces the fusion from): the coil
  // left out before the fusion is not in it.
  for (const auto& [name, text] : job_files(r, false)) {
    if (name == "fixes.csv") {
      EXPECT_EQ(parse_path_fixes(text, "fixes.csv", {}).size(), job.coils.size() - 1);
    }
  }
}

TEST(Job, AnotherUnitsCalibrationStopsNamingIt) {
  const JobFolder f(seeded(3, 1)), other(seeded(4, 1));
  const JobResult theirs = run_job(other.spec());
  const std::filesystem::path cal = f.dir / "other.calibration.json";
  f.write("other.calibration.json", job_files(theirs, false).front().second);
  JobSpec job = f.spec();
  job.procedure.clear();
  job.calibration = cal;
  try {
    run_job(job);
    FAIL() << "another unit's calibration taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(cal.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("do not fit"), std::string::npos) << e.what();
  }
}

TEST(Job, ACoilLogOfAnotherPoseStopsNamingTheLog) {
  // The first coil's log claimed for a station on the entry tangent (12° below the level run
  // where the unit truly stood): its md column and the job both say md 28.8.
  const JobFolder f(seeded(9, 0));
  JobSpec job = f.spec();
  const std::string name = job.coils[0].log.filename().string();
  std::string log = f.read(name);
  const std::string md = fmt::format(",{:.3f}\n", job.coils[0].md_m);
  for (std::size_t at = log.find(md); at != std::string::npos; at = log.find(md, at)) log.replace(at, md.size(), ",28.800\n");
  f.write(name, log);
  job.coils[0].md_m = 28.8;
  try {
    run_job(job);
    FAIL() << "a log of another pose taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("inclination"), std::string::npos) << e.what();
  }
}

TEST(Job, ACoilKilometresFromThePathStopsNamingTheJob) {
  const JobFolder f(seeded(11, 0));
  JobSpec job = f.spec();
  job.coils[1].position_N = Eigen::Vector3d(5000.0, 0.0, 0.0);
  try {
    run_job(job);
    FAIL() << "a coil 5 km off taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("coils[1].position_m"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find((f.dir / "job.json").string()), std::string::npos) << e.what();
  }
}

TEST(Job, FixesFileReadsBackAsThePathsInputWithItsVerdicts) {
  const JobFolder f(seeded(13));
  const JobResult r = run_job(f.spec());
  std::string fixes;
  for (const auto& [name, text] : job_files(r, false))
    if (name == "fixes.csv") fixes = text;
  const std::vector<PathFix> back = parse_path_fixes(fixes, "fixes.csv", {});
  ASSERT_EQ(back.size(), r.fixes.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_NEAR((back[i].rel_N - r.fixes[i].rel_N).norm(), 0.0, 1e-6);  // to the µm
    // σ written as their shortest round-trip text and squared back: to a few ulps.
    EXPECT_TRUE(back[i].rel_covariance_N.isApprox(r.fixes[i].rel_covariance_N, 1e-14));
  }
  EXPECT_NE(fixes.find(",used,normalised_residual,reason\n"), std::string::npos);
}

TEST(Job, StopsOnTheCallersOwnFlagsInEveryStep) {
  // A caller's fusion.stop is kept (not overwritten by read.stop), and the calibration polls the
  // job's read.stop: either set, the job throws Interrupted and makes nothing.
  const JobFolder f(seeded(17, 0));
  std::atomic<bool> fusion_stop{true}, read_stop{false};
  JobOptions o;
  o.fusion.stop = &fusion_stop;
  EXPECT_THROW(run_job(f.spec(), o), Interrupted);
  o.fusion.stop = nullptr;
  o.read.stop = &read_stop;
  read_stop = true;
  EXPECT_THROW(run_job(f.spec(), o), Interrupted);
  CalibrationOptions c;
  c.ml.stop = &read_stop;
  const Recording rec = read_procedure(f.dir / "unit.procedure.csv");
  EXPECT_THROW(calibrate(rec, c), Interrupted);  // the calibration's own solves poll it
}

}  // namespace
}  // namespace hddcal
