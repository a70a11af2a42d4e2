#include "hddcal/navigation/borepath/path_locator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "hddcal/core/errors.hpp"

namespace hddcal {

namespace {

constexpr int kSamples = 16;         ///< samples per course's arc
constexpr std::size_t kBlock = 32;   ///< courses per block

}  // namespace

PathLocator::PathLocator(const std::vector<BoreStation>& stations, const std::vector<Eigen::Vector3d>& positions_N)
    : stations_(&stations), positions_(&positions_N) {
  if (stations.size() < 2 || stations.size() != positions_N.size())
    throw ArgumentError("closest point: a path of two stations or more, a position each");
  for (std::size_t first = 0; first + 1 < stations.size(); first += kBlock) {
    Block b;
    b.first = first;
    b.last = std::min(first + kBlock, stations.size() - 1);
    Eigen::Vector3d lo = positions_N[first], hi = lo;
    double half_course = 0.0;
    for (std::size_t k = first; k <= b.last; ++k) {
      lo = lo.cwiseMin(positions_N[k]), hi = hi.cwiseMax(positions_N[k]);
      if (k > first) half_course = std::max(half_course, 0.5 * (stations[k].md_m - stations[k - 1].md_m));
    }
    b.center_N = 0.5 * (lo + hi);
    for (std::size_t k = first; k <= b.last; ++k) b.radius_m = std::max(b.radius_m, (positions_N[k] - b.center_N).norm());
    b.radius_m += half_course;
    step_m_ = std::max(step_m_, 2.0 * half_course / kSamples);
    blocks_.push_back(b);
  }
}

PathPoint PathLocator::closest(const Eigen::Vector3d& x) const {
  const std::vector<BoreStation>& plan = *stations_;
  const std::vector<Eigen::Vector3d>& pp = *positions_;
  // The blocks nearest first, by how near their sphere comes to x.
  std::vector<std::pair<double, std::size_t>> order;
  order.reserve(blocks_.size());
  for (std::size_t b = 0; b < blocks_.size(); ++b)
    order.emplace_back((blocks_[b].center_N - x).norm() - blocks_[b].radius_m, b);
  std::sort(order.begin(), order.end());
  double best_md = plan.front().md_m, best = std::numeric_limits<double>::infinity();  // best: squared distance
  std::vector<double> to_station(kBlock + 1);
  for (const auto& [bound, b] : order) {
    if (bound > 0 && bound * bound > best) break;  // this block and every one after it are farther
    const Block& blk = blocks_[b];
    for (std::size_t k = blk.first; k <= blk.last; ++k) {
      const double d = (pp[k] - x).norm();
      to_station[k - blk.first] = d;
      if (d * d < best) best = d * d, best_md = plan[k].md_m;
    }
    for (std::size_t k = blk.first + 1; k <= blk.last; ++k) {
      // Every point of the course's arc lies within half its length of one of its ends.
      const double near = std::min(to_station[k - 1 - blk.first], to_station[k - blk.first]) -
                          0.5 * (plan[k].md_m - plan[k - 1].md_m);
      if (near > 0 && near * near > best) continue;
      for (int j = 0; j <= kSamples; ++j) {
        const double md = plan[k - 1].md_m + (plan[k].md_m - plan[k - 1].md_m) * j / kSamples;
        const double d = (point_at_md(plan, pp, md).position_N - x).squaredNorm();
        if (d < best) best = d, best_md = md;
      }
    }
  }
  // The golden-section search within a sample's step either side of the best sample.
  double a = std::max(plan.front().md_m, best_md - step_m_), b = std::min(plan.back().md_m, best_md + step_m_);
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  const auto dist = [&](double md) { return (point_at_md(plan, pp, md).position_N - x).squaredNorm(); };
  double c = b - g * (b - a), d = a + g * (b - a), fc = dist(c), fd = dist(d);
  for (int it = 0; it < 80 && b - a > 1e-9; ++it) {
    if (fc < fd) b = d, d = c, fd = fc, c = b - g * (b - a), fc = dist(c);
    else a = c, c = d, fc = fd, d = a + g * (b - a), fd = dist(d);
  }
  return point_at_md(plan, pp, dist(0.5 * (a + b)) < best ? 0.5 * (a + b) : best_md);
}

PathPoint closest_point(const std::vector<BoreStation>& plan, const std::vector<Eigen::Vector3d>& pp,
                        const Eigen::Vector3d& x) {
  return PathLocator(plan, pp).closest(x);
}

PlanDeviation deviation_from_plan(const PathLocator& plan, const Eigen::Vector3d& x, const Eigen::Matrix3d& cov) {
  const PathPoint q = plan.closest(x);
  // The plan's frame at q: its tangent, and high side and right from the tangent's angles.
  const double inc = std::acos(std::clamp(q.tangent_N.z(), -1.0, 1.0));
  const double az = std::atan2(q.tangent_N.y(), q.tangent_N.x());
  const Eigen::Vector3d h = bore_high_side(inc, az), r = bore_right(az);
  const Eigen::Vector3d off = x - q.position_N;
  PlanDeviation dev;
  dev.plan_md_m = q.md_m;
  dev.distance_m = off.norm();
  dev.high_m = off.dot(h);
  dev.right_m = off.dot(r);
  dev.along_m = off.dot(q.tangent_N);
  dev.sigma_high_m = std::sqrt(std::max(0.0, h.dot(cov * h)));
  dev.sigma_right_m = std::sqrt(std::max(0.0, r.dot(cov * r)));
  return dev;
}

PlanDeviation deviation_from_plan(const std::vector<BoreStation>& plan, const std::vector<Eigen::Vector3d>& pp,
                                  const Eigen::Vector3d& x, const Eigen::Matrix3d& cov) {
  return deviation_from_plan(PathLocator(plan, pp), x, cov);
}

}  // namespace hddcal
