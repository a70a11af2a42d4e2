// Small statistics shared by the layers.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace hddcal {

/// The median of `values` (the upper one of the middle two for an even count); 0 when empty.
inline double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

}  // namespace hddcal
