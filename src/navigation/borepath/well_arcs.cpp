#include "hddcal/navigation/borepath/well_arcs.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/navigation/borepath/bore_path.hpp"

namespace hddcal {
namespace {

/// Below this dogleg (rad) a course is its chord (the arc's sagitta below 10⁻⁴ of its length).
constexpr double kStraightDogleg = 1e-6;
/// Courses per leaf of the index.
constexpr int kLeafCourses = 4;

}  // namespace

WellArcs well_arcs(const std::vector<BoreStation>& stations, const BorePath& path, const std::optional<TieOn>& tie_on,
                   bool fused) {
  const auto& p = fused && path.fused ? path.fused->position_N : path.survey.position_N;
  const auto& c = fused && path.fused ? path.fused->covariance_N : path.survey.covariance_N;
  if (stations.empty() || p.size() != stations.size() || c.size() != stations.size())
    throw ArgumentError("well arcs: one position and covariance per station");
  WellArcs w;
  if (tie_on && tie_on->station.md_m < stations.front().md_m - kMdRoundingM) {
    w.stations.push_back(tie_on->station);
    w.position_N.push_back(tie_on->position_N);
    w.covariance_N.push_back(Eigen::Matrix3d::Zero());
    w.first_station = 1;
  }
  w.stations.insert(w.stations.end(), stations.begin(), stations.end());
  w.position_N.insert(w.position_N.end(), p.begin(), p.end());
  w.covariance_N.insert(w.covariance_N.end(), c.begin(), c.end());
  return w;
}

WellArcs well_arcs(const WrittenPath& path) {
  if (path.stations.size() < 2 || path.position_N.size() != path.stations.size() ||
      path.covariance_N.size() != path.stations.size())
    throw ArgumentError("well arcs: a written path of two stations or more, a position and covariance each");
  return WellArcs{path.stations, path.position_N, path.covariance_N, 0};
}

WellArcs polyline_arcs(const AsBuiltLine& line) {
  const auto& v = line.points_N;
  if (v.size() < 2 || line.sigma_N.size() != v.size()) throw ArgumentError("as-built line: two points or more, a σ each");
  const auto station = [](double md, const Eigen::Vector3d& d) {
    return BoreStation{md, std::acos(std::clamp(d.z(), -1.0, 1.0)), wrap_2pi(std::atan2(d.y(), d.x())), ""};
  };
  WellArcs w;
  double md = 0.0;
  Eigen::Vector3d at = v.front();
  for (std::size_t i = 0; i + 1 < v.size(); ++i) {
    const Eigen::Vector3d d = (v[i + 1] - at).normalized();
    const Eigen::Matrix3d C = line.sigma_N[i].cwiseAbs2().asDiagonal();
    if (i == 0) {
      w.stations.push_back(station(md, d)), w.position_N.push_back(at), w.covariance_N.push_back(C);
    } else {
      // The vertex: a turn from the last segment's direction to this one's over a tiny course.
      BoreStation s = station(md + kVertexCourseM, d);
      const std::vector<Eigen::Vector3d> turn = minimum_curvature({w.stations.back(), s});
      at += turn[1];
      w.stations.push_back(s), w.position_N.push_back(at), w.covariance_N.push_back(C);
      md += kVertexCourseM;
    }
    const double length = (v[i + 1] - at).norm();
    md += length;
    at += length * d;
    w.stations.push_back(station(md, d)), w.position_N.push_back(at);
    w.covariance_N.push_back(line.sigma_N[i + 1].cwiseAbs2().asDiagonal());
  }
  return w;
}

WellPoint well_point(const WellArcs& w, double md) {
  const PathPoint q = point_at_md(w.stations, w.position_N, md);
  const MdBracket b = md_bracket(w.stations, q.md_m);
  return {q.md_m, q.position_N, q.tangent_N, (1 - b.w) * w.covariance_N[b.k0] + b.w * w.covariance_N[b.k1]};
}

ArcIndex::ArcIndex(const WellArcs& well) : well_(&well) {
  const auto& s = well.stations;
  if (s.size() < 2) throw ArgumentError("closest approach: a well of two points or more");
  for (std::size_t k = 1; k < s.size(); ++k) {
    Course c;
    c.p1 = well.position_N[k - 1];
    c.t1 = bore_tangent(s[k - 1].inclination_rad, s[k - 1].azimuth_rad);
    const Eigen::Vector3d t2 = bore_tangent(s[k].inclination_rad, s[k].azimuth_rad);
    c.md1 = s[k - 1].md_m;
    c.length = s[k].md_m - s[k - 1].md_m;
    c.dogleg = 2.0 * std::atan2((t2 - c.t1).norm(), (t2 + c.t1).norm());
    if (c.dogleg > kStraightDogleg) {
      // The course's circle: radius L/β, its centre along the part of t2 normal to t1.
      c.radius = c.length / c.dogleg;
      c.normal = (t2 - c.t1.dot(t2) * c.t1).normalized();
      c.centre = c.p1 + c.radius * c.normal;
    }
    courses_.push_back(c);
    middle_.push_back(point_at_md(s, well.position_N, c.md1 + 0.5 * c.length).position_N);
  }
  nodes_.reserve(2 * courses_.size() / kLeafCourses + 2);
  build(0, static_cast<int>(courses_.size()));
}

int ArcIndex::build(int lo, int hi) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.push_back({});
  Node n;
  n.lo = lo, n.hi = hi;
  if (hi - lo > kLeafCourses) {
    const int mid = lo + (hi - lo) / 2;
    n.left = build(lo, mid);
    n.right = build(mid, hi);
    const Node &a = nodes_[static_cast<std::size_t>(n.left)], &b = nodes_[static_cast<std::size_t>(n.right)];
    n.centre = 0.5 * (a.centre + b.centre);
    n.radius = std::max((a.centre - n.centre).norm() + a.radius, (b.centre - n.centre).norm() + b.radius);
  } else {
    // Every point of a course lies within half its length (along the arc) of its middle.
    n.centre = Eigen::Vector3d::Zero();
    for (int k = lo; k < hi; ++k) n.centre += middle_[static_cast<std::size_t>(k)];
    n.centre /= hi - lo;
    for (int k = lo; k < hi; ++k)
      n.radius = std::max(n.radius, (middle_[static_cast<std::size_t>(k)] - n.centre).norm() +
                                        0.5 * courses_[static_cast<std::size_t>(k)].length);
  }
  nodes_[static_cast<std::size_t>(id)] = n;
  return id;
}

std::pair<double, double> ArcIndex::on_course(std::size_t k, const Eigen::Vector3d& x) const {
  const Course& c = courses_[k];
  if (c.dogleg <= kStraightDogleg) {
    const double s = std::clamp((x - c.p1).dot(c.t1), 0.0, c.length);
    return {c.md1 + s, (c.p1 + s * c.t1 - x).squaredNorm()};
  }
  // The arc p(φ) = C − ρ cos φ n + ρ sin φ t1, φ ∈ [0, β]: |p − x|² = const − 2ρR cos(φ − φ*),
  // least at φ* (the direction of x in the circle's plane), else at the arc's nearer end.
  const Eigen::Vector3d v = x - c.centre;
  const double a = -v.dot(c.normal), b = v.dot(c.t1);
  double phi = std::atan2(b, a);
  if (phi < 0 || phi > c.dogleg) {
    // Outside the arc: the end nearer round the circle.
    const double to_start = std::abs(std::remainder(phi, 2 * kPi));
    const double to_end = std::abs(std::remainder(phi - c.dogleg, 2 * kPi));
    phi = to_start <= to_end ? 0.0 : c.dogleg;
  }
  const Eigen::Vector3d p = c.centre - c.radius * std::cos(phi) * c.normal + c.radius * std::sin(phi) * c.t1;
  return {c.md1 + phi * c.radius, (p - x).squaredNorm()};
}

WellPoint ArcIndex::nearest(const Eigen::Vector3d& x) const {
  double best = std::numeric_limits<double>::infinity(), best_md = well_->stations.front().md_m;
  // Branch and bound, the nearer child first: a node whose sphere lies farther than the best
  // found holds no closer point.
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const Node& n = nodes_[static_cast<std::size_t>(stack.back())];
    stack.pop_back();
    const double gap = std::max(0.0, (x - n.centre).norm() - n.radius);
    if (gap * gap >= best) continue;
    if (n.left < 0) {
      for (int k = n.lo; k < n.hi; ++k) {
        const auto [md, d2] = on_course(static_cast<std::size_t>(k), x);
        if (d2 < best) best = d2, best_md = md;
      }
      continue;
    }
    const Node &a = nodes_[static_cast<std::size_t>(n.left)], &b = nodes_[static_cast<std::size_t>(n.right)];
    const bool left_first = (x - a.centre).norm() - a.radius < (x - b.centre).norm() - b.radius;
    stack.push_back(left_first ? n.right : n.left);
    stack.push_back(left_first ? n.left : n.right);
  }
  return well_point(*well_, best_md);
}

}  // namespace hddcal
