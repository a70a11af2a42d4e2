// The one outlier policy (fix_selection.hpp) on verdicts made up to test it: its family-wise
// false alarm over many good fixes, and that no fix is left out while a worse one is kept.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "hddcal/navigation/borepath/fix_selection.hpp"

using namespace hddcal;

namespace {
std::vector<FixResult> with_probabilities(const std::vector<double>& p) {
  std::vector<FixResult> v(p.size());
  for (std::size_t f = 0; f < p.size(); ++f) v[f].chi2_probability = p[f];
  return v;
}
}  // namespace

// 200 good fixes: under the null each fix's tail probability is uniform on (0, 1). A per-fix
// threshold of 1e-3 leaves one out in 1 − 0.999^200 = 18 % of the runs; the family-wise one
// (Šidák) in 1e-3 of them: over 2,000 runs, at most 8 (the binomial's 99.99 % bound for 2).
TEST(FixSelection, FamilyWiseFalseAlarm) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int runs_with_a_drop = 0, per_fix_drops = 0;
  const std::size_t m = 200;
  for (int run = 0; run < 2000; ++run) {
    std::vector<double> p(m);
    for (auto& x : p) x = U(rng);
    const auto v = with_probabilities(p);
    FixSelectionSummary s;
    const auto kept = select_fixes(v, [&](const std::vector<bool>&) { return v; }, {}, s);
    runs_with_a_drop += std::count(kept.begin(), kept.end(), false) > 0 ? 1 : 0;
    per_fix_drops += *std::min_element(p.begin(), p.end()) < 1e-3 ? 1 : 0;
    EXPECT_NEAR(s.per_fix_probability, 1 - std::pow(1 - 1e-3, 1.0 / 200), 1e-15);
  }
  std::printf("runs leaving a good fix out: %d of 2000 (a per-fix 1e-3 would: %d)\n", runs_with_a_drop, per_fix_drops);
  EXPECT_LE(runs_with_a_drop, 8);
  EXPECT_GE(per_fix_drops, 300);  // ≈ 18 % of 2,000: the per-fix rule's rate, for contrast
}

// Verdicts that depend on what is kept: fix 0 is gross (its probability 1e-9 whatever is
// kept), fix 1 looks bad only while fix 0 is kept (it masks it), the rest are good. The rule
// leaves fix 0 out first, then takes fix 1 back: every fix kept passes, every fix left out is
// worse than every one kept.
TEST(FixSelection, NoFixLeftOutWhileAWorseIsKept) {
  const std::size_t m = 6;
  std::vector<FixResult> alone = with_probabilities({1e-9, 1e-8, 0.5, 0.4, 0.6, 0.3});
  const auto evaluate = [&](const std::vector<bool>& kept) {
    std::vector<double> p{1e-9, kept[0] ? 1e-7 : 0.2, 0.5, 0.4, 0.6, 0.3};
    return with_probabilities(p);
  };
  FixSelectionSummary s;
  const auto kept = select_fixes(alone, evaluate, {}, s);
  EXPECT_FALSE(kept[0]);
  EXPECT_TRUE(kept[1]);  // taken back once fix 0 no longer masks it
  for (std::size_t f = 2; f < m; ++f) EXPECT_TRUE(kept[f]);
  EXPECT_EQ(s.used, m - 1);
  EXPECT_EQ(s.taken_back, 1u);
  EXPECT_EQ(s.left_out_by_pre_test, 1u);
  EXPECT_FALSE(s.stopped_at_limit);
  const auto v = evaluate(kept);
  double worst_kept = 1, best_out = 0;
  for (std::size_t f = 0; f < m; ++f)
    (kept[f] ? worst_kept : best_out) = kept[f] ? std::min(worst_kept, v[f].chi2_probability) : std::max(best_out, v[f].chi2_probability);
  EXPECT_LT(best_out, worst_kept);
}
