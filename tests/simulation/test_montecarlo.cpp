// A small Monte Carlo at the paper's conditions (the 500-run table is in docs/):
// ml near the Cramér–Rao bound with honest 2σ intervals, and far better than the paper.
#include "hddcal/simulation/montecarlo.hpp"

#include <gtest/gtest.h>

using namespace hddcal;

TEST(MonteCarlo, MlIsEfficientAndHonestAndBeatsThePaper) {
  MonteCarloOptions o;
  o.runs = 120;
  o.seed = 1000;
  o.conditions.mag_noise_nT = 10.0;  // the paper's conditions: 0.3 mg, 10 nT, steps σ 0.5°, ...
  const MonteCarloResult r = run_montecarlo(o);
  ASSERT_EQ(r.runs_completed, 120);
  const auto& ml = r.methods[0];
  const auto& paper = r.methods[1];
  ASSERT_EQ(ml.method, Method::Ml);
  EXPECT_EQ(ml.failures, 0);
  // 120 runs estimate an RMS to ±6.5 % (1σ): 1.2 × (1 + 2 × 0.065) ≈ 1.35 as the test's limit.
  const Eigen::MatrixXd ratio = ml.rms_deg.cwiseQuotient(r.crb_deg);
  EXPECT_LT(ratio.maxCoeff(), 1.35) << ratio;
  EXPECT_GT(ratio.minCoeff(), 0.75) << ratio;  // no estimator beats the bound by more than chance
  // 2σ coverage: 95.4 % nominal, binomial σ 1.9 % at 120 runs.
  EXPECT_GT(ml.coverage.minCoeff(), 0.88) << ml.coverage;
  EXPECT_LT(ml.coverage.maxCoeff(), 1.0 + 1e-12);
  EXPECT_GT(paper.rms_deg.maxCoeff(), 3.0 * ml.rms_deg.maxCoeff());
}

TEST(MonteCarlo, StopsWhenAsked) {
  MonteCarloOptions o;
  o.runs = 1000;
  std::atomic<bool> stop{false};
  const MonteCarloResult r = run_montecarlo(o, [&](int done, int) { if (done >= 5) stop = true; }, &stop);
  EXPECT_TRUE(r.stopped);
  EXPECT_LT(r.runs_completed, 1000);
  EXPECT_GE(r.runs_completed, 5);
}
