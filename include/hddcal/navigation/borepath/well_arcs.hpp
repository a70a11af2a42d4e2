// A well as the closest-approach search reads it (docs/anticollision.md): minimum-curvature
// arcs between its points, from its tie-on, each point's covariance, linear in md between
// them; and an index over the arcs that finds the point of the well closest to any point
// exactly (on the circle of each course, in closed form) in logarithmic time.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "hddcal/core/as_built_line.hpp"
#include "hddcal/core/error_model.hpp"
#include "hddcal/core/written_path.hpp"
#include "hddcal/navigation/borepath/path_pipeline.hpp"

namespace hddcal {

struct WellArcs {
  /// The points: the tie-on's first where it lies before the first station, then the stations.
  std::vector<BoreStation> stations;
  std::vector<Eigen::Vector3d> position_N;   ///< north, east, TVD (m)
  std::vector<Eigen::Matrix3d> covariance_N; ///< m²; the tie-on's zero (it carries none of the survey's errors)
  std::size_t first_station = 0;             ///< the index of the first survey station (1 after a tie-on)
};

/// The arcs of a path compute_bore_path made from `stations` and `tie_on` (its survey-only or
/// fused positions and covariances: `fused` picks the fused where the path has them).
WellArcs well_arcs(const std::vector<BoreStation>& stations, const BorePath& path, const std::optional<TieOn>& tie_on,
                   bool fused = false);

/// A path as hddcal wrote it (PATH.csv read back): its stations' arcs through its positions as
/// written (a fused path's, conditioned on its fixes), its covariances as written.
WellArcs well_arcs(const WrittenPath& path);

/// An as-built line as arcs: its straight segments, md the length along the line from its first
/// point; each vertex a turn over a course of kVertexCourseM (its points' covariances the
/// vertex's σ² per axis).
inline constexpr double kVertexCourseM = 1e-6;
WellArcs polyline_arcs(const AsBuiltLine& line);

/// The point of a well at an md: on its course's arc, the covariance linear in md between the
/// course's ends.
struct WellPoint {
  double md_m = 0.0;
  Eigen::Vector3d position_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d tangent_N = Eigen::Vector3d::UnitZ();
  Eigen::Matrix3d covariance_N = Eigen::Matrix3d::Zero();
};
WellPoint well_point(const WellArcs& well, double md_m);

/// Finds a well's closest point to any point: a tree of bounding spheres over its courses
/// (each course's arc within half its length of its middle), searched branch and bound; on
/// each course the closest point of its circle's arc in closed form.
class ArcIndex {
 public:
  explicit ArcIndex(const WellArcs& well);
  /// The well's point closest to `x_N` (m), exact to rounding.
  WellPoint nearest(const Eigen::Vector3d& x_N) const;

 private:
  struct Course {
    Eigen::Vector3d p1, t1, centre, normal;  ///< start, start tangent; the circle's centre and in-plane normal
    double md1 = 0, length = 0, dogleg = 0, radius = 0;
  };
  struct Node {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    double radius = 0;
    int lo = 0, hi = 0, left = -1, right = -1;  ///< courses [lo, hi); children where not a leaf
  };
  int build(int lo, int hi);
  /// The md (m) of course `k`'s point closest to `x` and its squared distance.
  std::pair<double, double> on_course(std::size_t k, const Eigen::Vector3d& x) const;
  const WellArcs* well_;
  std::vector<Course> courses_;
  std::vector<Eigen::Vector3d> middle_;  ///< each course's arc at its middle md
  std::vector<Node> nodes_;
};

}  // namespace hddcal
