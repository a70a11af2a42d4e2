// Checks that a recording holds the rotations the calibration needs, and the first guess of
// the step angles from the readings.
#include <fmt/format.h>

#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <complex>

#include "hddcal/core/errors.hpp"
#include "hddcal/io/plausibility.hpp"
#include "hddcal/procedure/coverage.hpp"
#include "hddcal/core/rotation.hpp"

namespace hddcal {
namespace {

// Plane coordinates (u, v) about the rotation axis such that a passive rotation by a moves the
// angle atan2(v, u) by −a: (y, z) about x for the roll, (x, y) about z for the azimuth.
std::pair<int, int> plane_axes(StepKind r) {
  return r == StepKind::Roll ? std::pair{1, 2} : std::pair{0, 1};
}

std::string line_range(const Recording& rec, const std::vector<std::size_t>& idx) {
  if (idx.empty()) return "";
  std::size_t lo = SIZE_MAX, hi = 0;
  for (auto i : idx) {
    if (rec.steps[i].line == 0) return "";
    lo = std::min(lo, rec.steps[i].line);
    hi = std::max(hi, rec.steps[i].line);
  }
  return fmt::format(" (lines {}–{})", lo, hi);
}

// Centre of the circle the readings of triad k trace in the (u, v) plane: the algebraic
// (Kåsa) least-squares fit u² + v² = 2a·u + 2b·v + c, right for arcs as well as full turns;
// the centroid where the points do not span a circle.
Eigen::Vector2d circle_centre(const Recording& rec, const std::vector<std::size_t>& idx, std::size_t k,
                              int u, int v) {
  const auto n = static_cast<Eigen::Index>(idx.size());
  Eigen::MatrixXd A(n, 3);
  Eigen::VectorXd b(n);
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& m = rec.steps[idx[static_cast<std::size_t>(i)]].readings[k];
    A.row(i) << 2 * m[u], 2 * m[v], 1.0;
    b[i] = m[u] * m[u] + m[v] * m[v];
    centroid += Eigen::Vector2d(m[u], m[v]);
  }
  centroid /= static_cast<double>(n);
  if (n < 3) return centroid;
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  if (qr.rank() < 3) return centroid;
  const Eigen::Vector3d x = qr.solve(b);
  return x.head<2>().allFinite() ? Eigen::Vector2d(x.head<2>()) : centroid;
}

}  // namespace

std::vector<std::string> roll_groups(const Recording& rec) {
  std::vector<std::string> groups;
  for (auto i : rec.steps_of(StepKind::Roll))
    if (std::find(groups.begin(), groups.end(), rec.steps[i].group) == groups.end()) groups.push_back(rec.steps[i].group);
  return groups;
}

bool has_static_shots(const Recording& rec) {
  return std::any_of(rec.steps.begin(), rec.steps.end(), [](const Step& s) { return s.rotation == StepKind::Static; });
}

std::vector<double> initial_step_angles(const Recording& rec, StepKind rotation) {
  const auto idx = rec.steps_of(rotation);
  std::vector<double> out(idx.size(), 0.0);
  if (idx.empty()) return out;
  const auto [u, v] = plane_axes(rotation);
  // Circular mean over triads of the angle change, weighted by (radius / typical noise)².
  std::vector<std::complex<double>> sum(idx.size(), 0.0);
  for (std::size_t k = 0; k < rec.triads.size(); ++k) {
    const double noise = typical_noise(rec.triads[k].kind);
    const Eigen::Vector2d centre = circle_centre(rec, idx, k, u, v);
    std::vector<std::complex<double>> z;
    for (auto i : idx)
      z.emplace_back(rec.steps[i].readings[k][u] - centre[0], rec.steps[i].readings[k][v] - centre[1]);
    for (std::size_t s = 0; s < idx.size(); ++s) {
      const double w = std::norm(z[s]) / (noise * noise);
      if (std::abs(z[s]) == 0.0 || std::abs(z[0]) == 0.0) continue;
      // angle change θ_0 − θ_s equals the rotation a_s − a_0
      sum[s] += w * (z[0] / z[s]) / std::abs(z[0] / z[s]);
    }
  }
  double a0 = 0.0;
  if (rotation == StepKind::Roll) {
    // Absolute roll of step 0 from gravity: f_H = Tx(φ)[0,0,g] = [0, g sin φ, g cos φ].
    const auto& a = rec.steps[idx[0]].readings[rec.accelerometer()];
    a0 = std::atan2(a[1], a[2]);
  }
  double prev = a0;
  for (std::size_t s = 0; s < idx.size(); ++s) {
    double a = a0 + (std::abs(sum[s]) > 0 ? std::arg(sum[s]) : 0.0);
    a = prev + wrap_pi(a - prev);  // continuous along the recording order
    out[s] = prev = a;
  }
  return out;
}

void check_readings(const Recording& rec, const ReadOptions& limits) {
  bool has_acc = false;
  for (const auto& t : rec.triads) has_acc |= t.kind == TriadKind::Accelerometer;
  if (!has_acc) throw ObservabilityError("the recording has no accelerometer (acc_x, acc_y, acc_z)");
  if (rec.magnetometers().empty())
    throw ObservabilityError("the recording has no magnetometer (mag1_x, mag1_y, mag1_z)");
  for (std::size_t i = 0; i < rec.steps.size(); ++i) {
    const Step& s = rec.steps[i];
    if (s.readings.size() != rec.triads.size())
      throw ArgumentError(fmt::format("step {}: {} readings for {} triads", i, s.readings.size(), rec.triads.size()));
    for (std::size_t k = 0; k < s.readings.size(); ++k) {
      const auto where = [&] {
        return fmt::format("step {} ({} {}{}): {} reading", i, to_string(s.rotation), s.index,
                           s.line ? fmt::format(", line {}", s.line) : "", rec.triads[k].name);
      };
      if (!s.readings[k].allFinite()) throw ArgumentError(where() + " is not finite");
      const std::string why = implausible_reading(s.readings[k], rec.triads[k].kind, false, limits);
      if (!why.empty()) throw ArgumentError(fmt::format("{} |m| = {}", where(), why));
    }
  }
}

void check_coverage(const Recording& rec, const CoverageOptions& options) {
  options.validate();
  check_readings(rec, options.limits);
  const std::vector<std::string> groups = roll_groups(rec);
  if (groups.size() > 1)
    throw ObservabilityError(fmt::format(
        "the recording has {} roll groups; this method needs the paper's single level roll turn "
        "(several roll groups at other pointings need the general model: calibrate_general)",
        groups.size()));
  for (StepKind r : {StepKind::Roll, StepKind::Azimuth}) {
    const auto idx = rec.steps_of(r);
    const char* name = to_string(r);
    const char* what = r == StepKind::Roll
                           ? "it determines the azimuth and pitch misalignments"
                           : "it determines the roll misalignments and the turntable tilt";
    if (idx.empty())
      throw ObservabilityError(
          fmt::format("the recording has no {} rotation: {}; record a full {} turn", name, what, name));
    if (static_cast<int>(idx.size()) < options.min_steps)
      throw ObservabilityError(fmt::format("the {} rotation has only {} steps{}; at least {} are "
                                           "needed over a full turn",
                                           name, idx.size(), line_range(rec, idx), options.min_steps));
    auto angles = initial_step_angles(rec, r);
    for (auto& a : angles) a = wrap_2pi(a);
    std::sort(angles.begin(), angles.end());
    double gap = angles.front() + 2 * kPi - angles.back();
    for (std::size_t s = 1; s < angles.size(); ++s) gap = std::max(gap, angles[s] - angles[s - 1]);
    if (rad2deg(gap) > options.max_gap_deg)
      throw ObservabilityError(fmt::format(
          "the {} rotation covers only about {:.0f}° of a full turn{} (largest gap {:.0f}°, at "
          "most {:.0f}° allowed); record a full turn",
          name, 360.0 - rad2deg(gap), line_range(rec, idx), rad2deg(gap), options.max_gap_deg));
  }
}

void CoverageOptions::validate() const {
  if (min_steps < 1 || min_group_steps < 1) throw ArgumentError("coverage: the fewest steps must be at least 1");
  if (!(max_gap_deg > 0 && max_gap_deg <= 360)) throw ArgumentError("coverage: the largest gap must lie in (0°, 360°]");
  limits.validate();
}

}  // namespace hddcal
