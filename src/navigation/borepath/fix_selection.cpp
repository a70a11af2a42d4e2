// The one outlier policy of the conditioning on fixes (fix_selection.hpp).
#include "hddcal/navigation/borepath/fix_selection.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "hddcal/core/errors.hpp"

namespace hddcal {

void FixSelectionOptions::validate() const {
  if (!(false_alarm > 0 && false_alarm < 0.5)) throw ArgumentError("the fixes' false-alarm probability must lie in (0, 0.5)");
}

double chi2_3_tail(double x) {
  if (!(x > 0)) return 1.0;
  return std::erfc(std::sqrt(x / 2)) + std::sqrt(2 * x / std::numbers::pi) * std::exp(-x / 2);
}

double per_fix_probability(double false_alarm, std::size_t m) {
  if (m <= 1) return false_alarm;
  return -std::expm1(std::log1p(-false_alarm) / static_cast<double>(m));
}

std::string FixSelectionSummary::brief() const {
  std::string out = fmt::format("{} of {} fixes used", used, fixes);
  if (left_out_by_pre_test + left_out_by_others > 0)
    out += fmt::format(" ({} left out against the surveys alone, {} by the others)", left_out_by_pre_test,
                       left_out_by_others);
  out += fmt::format(", {} passes, each fix's χ²(3) tail below {:.2g} left out", passes, per_fix_probability);
  if (stopped_at_limit) out += "; the selection stopped at its limit of changes";
  return out;
}

std::vector<bool> select_fixes(const std::vector<FixResult>& alone,
                               const std::function<std::vector<FixResult>(const std::vector<bool>&)>& evaluate,
                               const FixSelectionOptions& options, FixSelectionSummary& summary) {
  options.validate();
  const std::size_t m = alone.size();
  summary = FixSelectionSummary{};
  summary.fixes = m;
  summary.per_fix_probability = per_fix_probability(options.false_alarm, m);
  const double alpha = summary.per_fix_probability;
  std::vector<bool> kept(m), pre_out(m);
  for (std::size_t f = 0; f < m; ++f) {
    kept[f] = alone[f].chi2_probability >= alpha;
    pre_out[f] = !kept[f];
  }
  std::vector<int> returns(m, 0);
  const std::size_t limit = 4 * m + 2;
  std::size_t change = 0;
  for (; change <= limit; ++change) {
    const std::vector<FixResult> v = evaluate(kept);
    ++summary.passes;
    std::size_t worst = m, best = m, count = 0;
    for (std::size_t f = 0; f < m; ++f) {
      const double p = v[f].chi2_probability;
      if (kept[f]) {
        ++count;
        if (worst == m || p < v[worst].chi2_probability) worst = f;
      } else if (returns[f] < 2 && p >= alpha && (best == m || p > v[best].chi2_probability)) {
        best = f;
      }
    }
    if (count > 1 && v[worst].chi2_probability < alpha) {
      kept[worst] = false;  // 2.
    } else if (best < m) {
      kept[best] = true;  // 3.
      ++returns[best];
      ++summary.taken_back;
    } else {
      break;
    }
  }
  summary.stopped_at_limit = change > limit;
  for (std::size_t f = 0; f < m; ++f) {
    summary.used += kept[f] ? 1 : 0;
    if (!kept[f]) ++(pre_out[f] ? summary.left_out_by_pre_test : summary.left_out_by_others);
  }
  return kept;
}

}  // namespace hddcal
