// The crossing while it is drilled (job/live_job.hpp) on a simulated job written as it is
// drilled: the stations appended a few rows at a time, each coil's log once the bore has passed
// it. Checked against the job run on everything (run_job) and against the simulator's truth:
// the states taken on follow the batch within a fraction of their σ, a refit makes them the
// batch's, a row still being written waits, a malformed one is said and the last state stays.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hddcal/io/job_spec.hpp"
#include "hddcal/job/job.hpp"
#include "hddcal/job/live_job.hpp"
#include "hddcal/simulation/job_simulation.hpp"

namespace hddcal {
namespace {

/// A simulated job in two folders of its own: `whole` as simulated, `live` drilled row by row.
struct DrilledJob {
  std::filesystem::path whole, live;
  SimulatedJob sim;
  std::vector<std::string> lines;  ///< the stations recording's lines (the header first)
  std::size_t written = 0;         ///< rows in live/stations.csv
  explicit DrilledJob(std::uint64_t seed) {
    JobSimSpec spec;
    spec.seed = seed;
    sim = simulate_job(spec);
    const std::string tag = std::to_string(::getpid()) + "_" + std::to_string(seed);
    whole = std::filesystem::temp_directory_path() / ("hddcal_live_whole_" + tag);
    live = std::filesystem::temp_directory_path() / ("hddcal_live_" + tag);
    std::filesystem::remove_all(whole), std::filesystem::remove_all(live);
    write_simulated_job(sim, whole);
    std::filesystem::copy(whole, live);
    std::ifstream in(whole / "stations.csv");
    for (std::string l; std::getline(in, l);) lines.push_back(l + "\n");
    for (const JobCoil& c : read_job_spec(whole / "job.json").coils) std::filesystem::remove(live / c.log.filename());
  }
  ~DrilledJob() { std::filesystem::remove_all(whole), std::filesystem::remove_all(live); }
  /// The stations drilled to `rows` rows, and the coils' logs the bore has passed.
  void drill_to(std::size_t rows, const std::string& half_row = "") {
    std::ofstream out(live / "stations.csv", std::ios::trunc);
    for (std::size_t k = 0; k <= rows; ++k) out << lines[k];
    out << half_row;
    written = rows;
    const double reached = sim.truth.stations[rows - 1].md_m;
    for (const JobCoil& c : read_job_spec(whole / "job.json").coils)
      if (c.md_m <= reached + 1e-3 && !std::filesystem::exists(live / c.log.filename()))
        std::filesystem::copy_file(c.log, live / c.log.filename());
  }
};

/// The squared Mahalanobis distance of the live state's exit from the batch's under `C`.
double d2(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Matrix3d& C) {
  const Eigen::Vector3d d = a - b;
  return d.dot(C.ldlt().solve(d));
}

TEST(LiveJob, FollowsTheJobAsItIsDrilledAndARefitMakesItTheBatchs) {
  DrilledJob job(21);
  const std::size_t n = job.lines.size() - 1;
  LiveJobOptions o;
  o.refit_in_background = false;  // the refit run by the refresh after the one that calls for it
  o.refit_growth = 10.0;          // none while drilling: the states taken on are checked
  LiveJob live(job.live / "job.json", o);
  job.drill_to(n / 2);
  ASSERT_TRUE(live.refresh()) << live.error();
  EXPECT_FALSE(live.extended());  // the first state: the job run
  EXPECT_FALSE(live.refresh());   // nothing changed
  int taken_on = 0;
  for (std::size_t rows = n / 2 + 7; rows < n; rows += 7) {
    job.drill_to(rows);
    ASSERT_TRUE(live.refresh()) << live.error();
    ASSERT_TRUE(live.error().empty()) << live.error();
    taken_on += live.extended();
    ASSERT_EQ(live.result()->stations_log.rows.size(), rows);
  }
  job.drill_to(n);
  ASSERT_TRUE(live.refresh());
  EXPECT_TRUE(live.extended());
  EXPECT_GE(taken_on, 5);
  const JobResult batch = run_job(read_job_spec(job.whole / "job.json"));
  const JobResult& r = *live.result();
  ASSERT_EQ(r.stations.size(), batch.stations.size());
  ASSERT_EQ(r.fixes.size(), batch.fixes.size());
  // The exit taken on with the estimates of half the stations held: within 0.5σ of the batch's,
  // and the truth within its 99 % region (χ²(3)).
  const Eigen::Matrix3d& C = batch.path.covariance_N().back();
  const Eigen::Vector3d exit = job.sim.truth.stations.back().position_N;
  std::printf("live: exit %.2f σ from the batch's, d² %.2f to the truth\n",
              std::sqrt(d2(r.path.position_N().back(), batch.path.position_N().back(), C)),
              d2(r.path.position_N().back(), exit, r.path.covariance_N().back()));
  EXPECT_LT(d2(r.path.position_N().back(), batch.path.position_N().back(), C), 0.25);
  EXPECT_LT(d2(r.path.position_N().back(), exit, r.path.covariance_N().back()), 11.34);
  // A refit (the job run again on everything, in the background) makes the state the batch's.
  LiveJobOptions every = o;
  every.refit_growth = 0.0, every.refit_min_rows = 0, every.refit_in_background = true;
  LiveJob refit(job.live / "job.json", every);
  job.drill_to(n - 3);
  ASSERT_TRUE(refit.refresh());
  job.drill_to(n);
  ASSERT_TRUE(refit.refresh());
  EXPECT_TRUE(refit.extended());
  ASSERT_TRUE(refit.settle());
  EXPECT_FALSE(refit.extended());
  const JobResult& s = *refit.result();
  ASSERT_EQ(s.path.position_N().size(), batch.path.position_N().size());
  for (std::size_t k = 0; k < s.path.position_N().size(); ++k)
    ASSERT_LT((s.path.position_N()[k] - batch.path.position_N()[k]).norm(), 1e-6) << k;
}

TEST(LiveJob, AHalfWrittenRowWaitsAndAMalformedOneIsSaidWithTheLastStateKept) {
  DrilledJob job(22);
  const std::size_t n = job.lines.size() - 1;
  LiveJob live(job.live / "job.json", {});
  job.drill_to(n - 10);
  ASSERT_TRUE(live.refresh()) << live.error();
  const std::uint64_t v = live.version();
  // A row still being written (no line end): the state waits for the rest.
  const std::string next = job.lines[n - 9];
  job.drill_to(n - 10, next.substr(0, next.size() / 2));
  live.refresh();
  EXPECT_TRUE(live.error().empty()) << live.error();
  EXPECT_EQ(live.result()->stations_log.rows.size(), n - 10);
  // The rest written: taken on.
  job.drill_to(n - 9);
  ASSERT_TRUE(live.refresh());
  EXPECT_EQ(live.result()->stations_log.rows.size(), n - 9);
  EXPECT_GT(live.version(), v);
  // A malformed row (a reading not a number): said with its file, line and column; the last
  // good state stays on screen.
  std::string bad = job.lines[n - 8];
  bad.replace(bad.find(',', bad.find(',') + 1) + 1, 3, "x!y");
  job.drill_to(n - 9, bad);
  EXPECT_TRUE(live.refresh());
  EXPECT_NE(live.error().find((job.live / "stations.csv").string() + ":" + std::to_string(n - 7)), std::string::npos)
      << live.error();
  EXPECT_EQ(live.result()->stations_log.rows.size(), n - 9);
  // Mended: the error gone, the state on.
  job.drill_to(n - 8);
  ASSERT_TRUE(live.refresh());
  EXPECT_TRUE(live.error().empty()) << live.error();
  EXPECT_EQ(live.result()->stations_log.rows.size(), n - 8);
}

}  // namespace
}  // namespace hddcal
