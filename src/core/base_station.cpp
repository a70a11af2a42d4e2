#include "hddcal/core/base_station.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "hddcal/core/errors.hpp"

namespace hddcal {

namespace {

/// The most missing samples around a time that interpolation bridges.
constexpr double kMaxGapIntervals = 5.0;

/// `value_of_sample(i)` at `t`, linear between the nearest samples on either side that have one.
template <class Value, class Get, class Has>
Value at_time(const BaseStationRecord& r, double t, Get value_of_sample, Has has) {
  const auto& ts = r.time_s;
  if (ts.empty() || !(t >= ts.front() && t <= ts.back()))
    throw ArgumentError(fmt::format("{}: the time {:.1f} s lies outside the base station's record ({:.1f} … {:.1f} s)",
                                    r.source, t, ts.empty() ? 0.0 : ts.front(), ts.empty() ? 0.0 : ts.back()));
  std::size_t hi = static_cast<std::size_t>(std::lower_bound(ts.begin(), ts.end(), t) - ts.begin());
  std::size_t lo = hi;
  if (ts[hi] > t) lo = hi - 1;
  while (!has(lo) && lo > 0 && t - ts[lo] <= kMaxGapIntervals * r.interval_s) --lo;
  while (!has(hi) && hi + 1 < ts.size() && ts[hi] - t <= kMaxGapIntervals * r.interval_s) ++hi;
  if (!has(lo) || !has(hi) || ts[hi] - ts[lo] > (kMaxGapIntervals + 1) * r.interval_s)
    throw ArgumentError(fmt::format("{}: the base station's record has a gap at {:.1f} s (no sample within {:g} "
                                    "intervals on both sides)",
                                    r.source, t, kMaxGapIntervals));
  const double w = ts[hi] > ts[lo] ? (t - ts[lo]) / (ts[hi] - ts[lo]) : 0.0;
  return Value((1 - w) * value_of_sample(lo) + w * value_of_sample(hi));
}

}  // namespace

bool BaseStationRecord::has_vector() const {
  return std::any_of(field_NED_nT.begin(), field_NED_nT.end(), [](const Eigen::Vector3d& v) { return v.allFinite(); });
}

Eigen::Vector3d field_variation_nT(const BaseStationRecord& r, double t0_s, double t_s) {
  const auto value = [&](std::size_t i) { return r.field_NED_nT[i]; };
  const auto has = [&](std::size_t i) { return r.field_NED_nT[i].allFinite(); };
  if (!r.has_vector()) throw ArgumentError(fmt::format("{}: the base station records no vector (F alone)", r.source));
  return at_time<Eigen::Vector3d>(r, t_s, value, has) - at_time<Eigen::Vector3d>(r, t0_s, value, has);
}

double total_variation_nT(const BaseStationRecord& r, double t0_s, double t_s) {
  const auto value = [&](std::size_t i) { return r.total_nT[i]; };
  const auto has = [&](std::size_t i) { return std::isfinite(r.total_nT[i]); };
  return at_time<double>(r, t_s, value, has) - at_time<double>(r, t0_s, value, has);
}

}  // namespace hddcal
