#include "hddcal/core/bha.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "hddcal/core/errors.hpp"

namespace hddcal {
namespace {

/// The pole model holds for a magnetometer at least this far from a steel end (m).
constexpr double kMinPoleDistance_m = 0.01;
/// Positions beyond this (m) are not of a bottom-hole assembly.
constexpr double kMaxPosition_m = 100.0;

}  // namespace

void BhaGeometry::validate() const {
  if (magnetometers.empty() || magnetometers.size() != positions_m.size())
    throw ArgumentError("BHA: one position per magnetometer is needed");
  for (std::size_t k = 0; k < magnetometers.size(); ++k)
    if (std::count(magnetometers.begin(), magnetometers.end(), magnetometers[k]) > 1)
      throw ArgumentError(fmt::format("BHA: magnetometer '{}' given twice", magnetometers[k]));
  auto check = [](double x, const std::string& what) {
    if (!std::isfinite(x) || std::abs(x) > kMaxPosition_m)
      throw ArgumentError(fmt::format("BHA: {} must be a position within ±{:g} m", what, kMaxPosition_m));
  };
  if (!steel_ahead_m && !steel_behind_m) throw ArgumentError("BHA: no steel ahead or behind: nothing to model");
  if (steel_ahead_m) check(*steel_ahead_m, "steel_ahead_m");
  if (steel_behind_m) check(*steel_behind_m, "steel_behind_m");
  for (std::size_t k = 0; k < magnetometers.size(); ++k) {
    check(positions_m[k], magnetometers[k]);
    if (steel_ahead_m && !(positions_m[k] < *steel_ahead_m - kMinPoleDistance_m))
      throw ArgumentError(fmt::format("BHA: {} at {:g} m is not behind the steel ahead ({:g} m)", magnetometers[k],
                                      positions_m[k], *steel_ahead_m));
    if (steel_behind_m && !(positions_m[k] > *steel_behind_m + kMinPoleDistance_m))
      throw ArgumentError(fmt::format("BHA: {} at {:g} m is not ahead of the steel behind ({:g} m)", magnetometers[k],
                                      positions_m[k], *steel_behind_m));
  }
}

int BhaGeometry::num_poles() const { return (steel_behind_m ? 1 : 0) + (steel_ahead_m ? 1 : 0); }

std::vector<std::string> BhaGeometry::pole_names() const {
  std::vector<std::string> out;
  if (steel_behind_m) out.emplace_back("pole behind");
  if (steel_ahead_m) out.emplace_back("pole ahead");
  return out;
}

Eigen::VectorXd BhaGeometry::axial_coefficients(const std::string& name) const {
  const auto it = std::find(magnetometers.begin(), magnetometers.end(), name);
  if (it == magnetometers.end()) throw ArgumentError(fmt::format("BHA: no position for magnetometer '{}'", name));
  const double x = positions_m[static_cast<std::size_t>(it - magnetometers.begin())];
  Eigen::VectorXd a(num_poles());
  int j = 0;
  // Away from the pole: +x ahead of the steel behind, −x behind the steel ahead.
  if (steel_behind_m) a[j++] = 1.0 / ((x - *steel_behind_m) * (x - *steel_behind_m));
  if (steel_ahead_m) a[j++] = -1.0 / ((*steel_ahead_m - x) * (*steel_ahead_m - x));
  return a;
}

}  // namespace hddcal
