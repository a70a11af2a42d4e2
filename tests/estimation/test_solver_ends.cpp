// Where the robust fit's solves end (estimation/solver.hpp, SolveStage; private): the default
// sequence's result against its final solve continued to machine precision
// (SolveStage::Converged), in units of the parameters' own σ. The ends are there for speed
//; what they may cost is numerical noise, far below the statistical σ.
#include <gtest/gtest.h>

#include <cmath>

#include "estimation/robust_fit.hpp"
#include "estimation/rotations_model.hpp"
#include "hddcal/io/io.hpp"
#include "../test_helpers.hpp"

namespace hddcal::detail {
namespace {

/// Largest |a − b| / σ over the angles and offsets of every triad, σ from `cov`.
double worst_in_sigma(const MlParameters& a, const MlParameters& b, const GlobalCovariance& cov) {
  double worst = 0.0;
  for (std::size_t c = 0; c < cov.columns.size(); ++c) {
    const ParameterId& id = cov.columns[c].id;
    if (id.quantity != Quantity::Misalignment && id.quantity != Quantity::Offset) continue;
    const auto k = static_cast<std::size_t>(id.owner);
    const double d = id.quantity == Quantity::Misalignment ? a.angles[k][id.component] - b.angles[k][id.component]
                                                           : a.offsets[k][id.component] - b.offsets[k][id.component];
    const auto i = static_cast<Eigen::Index>(c);
    worst = std::max(worst, std::abs(d) / std::sqrt(cov.covariance(i, i)));
  }
  return worst;
}

class SolverEnds : public ::testing::TestWithParam<std::string> {};

// The final solve's end (an accepted step lowering ½χ² by ≤ 1e-7, i.e. a step of ~4.5·10⁻⁴ σ
// in the Mahalanobis norm, with steps shrinking ~30× each): continuing it to machine precision
// moves no angle or offset by more than 1e-3 of its σ (measured: 1.3·10⁻⁵ σ on paper-unit; on
// unit-b the relative tolerance ends the solve first, and nothing moves).
TEST_P(SolverEnds, FinalSolveEndsWithinAThousandthOfSigma) {
  const Recording rec = read_procedure(test::data(GetParam() + ".procedure.csv"));
  const MlOptions options;
  RotationsProblem model(rec, initial_parameters(rec), options.estimate_tilt);
  fit_robustly(model, rec, options, "test fit");
  const MlParameters ended = model.parameters();
  const GlobalCovariance cov = global_covariance(model);
  // The problem keeps the last build's σ and losses: the same final solve, continued.
  const auto summary = model.solve(options.max_iterations, SolveStage::Converged);
  EXPECT_NE(summary.termination_type, ceres::FAILURE);
  EXPECT_LT(worst_in_sigma(ended, model.parameters(), cov), 1e-3);
}

INSTANTIATE_TEST_SUITE_P(SharedExamples, SolverEnds, ::testing::Values("paper-unit", "unit-b"));

}  // namespace
}  // namespace hddcal::detail
