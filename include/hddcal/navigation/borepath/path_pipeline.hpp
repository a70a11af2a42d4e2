// The bore-path pipeline: survey stations from their tie-on to positions in the site's frame
// with their covariance, and a designed path tied on in the same frame with every station's
// deviation from it. One call for what `hddcal path` and Python's `path()` report.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "hddcal/core/error_model.hpp"
#include "hddcal/navigation/borepath/bore_path.hpp"
#include "hddcal/navigation/borepath/path_locator.hpp"
#include "hddcal/navigation/borepath/path_fusion.hpp"
#include "hddcal/navigation/borepath/path_uncertainty.hpp"

namespace hddcal {

struct BorePathOptions {
  /// The error model's propagation (first course, tortuosity, per-source covariances). Its
  /// origin_N is set by the pipeline from the tie-on.
  PathUncertaintyOptions uncertainty;
  /// Where the survey starts: its station and position (north, east, TVD; m). Its md must not
  /// exceed the first station's; the course from it to the first station is surveyed like any
  /// other (the tie-on itself carries no error of this survey). Without it the first station
  /// is the origin (0, 0, 0) at its own md: an HDD entry, not the foot of a vertical hole.
  std::optional<TieOn> tie_on;
  /// Where the plan starts. Without it the plan is tied to the survey: the plan's point at the
  /// tie-on's md (without a tie-on, at the first station's md) lies where the survey starts.
  std::optional<TieOn> plan_tie_on;
  /// How coil fixes are tested and fused (with fixes only).
  FusionOptions fusion;
  /// Throws ArgumentError for a tie-on that is not finite, an inclination outside 0…180°.
  void validate() const;
};

struct BorePath {
  /// The survey stations, positions (N, E, TVD: the site's frame), covariance per station.
  PathUncertainty survey;
  /// The plan's stations (with its tie-on first where one was prepended) and their positions
  /// in the same frame; empty without a plan.
  std::vector<BoreStation> plan_stations;
  std::vector<Eigen::Vector3d> plan_N;
  /// With coil fixes: every station conditioned on them (the survey's stations, without a
  /// prepended tie-on), and each fix's verdict. Empty without fixes.
  std::optional<FusedPath> fused;
  /// Per survey station its deviation from the plan (empty without a plan): from the fused
  /// path where there are fixes.
  std::vector<PlanDeviation> deviations;
  /// The positions and covariances the path reports: the fused ones, else the survey's.
  const std::vector<Eigen::Vector3d>& position_N() const { return fused ? fused->position_N : survey.position_N; }
  const std::vector<Eigen::Matrix3d>& covariance_N() const { return fused ? fused->covariance_N : survey.covariance_N; }
};

/// `stations` from the tie-on: the tie-on's station first unless it is at the first station's
/// md (then the first station lies at the tie-on's position); `prepended` says which. Throws
/// ArgumentError (naming `what`) for a tie-on beyond the first station (an md that looks like
/// feet said so), turning the bore round, or whose course to the first station bends beyond
/// what a drill string takes (kMaxDoglegPer30mDeg); with the site's `declination_rad`, a tie-on
/// azimuth that is magnetic where true was asked is named as such.
std::vector<BoreStation> stations_from_tie_on(const std::vector<BoreStation>& stations, const TieOn& tie_on,
                                              const char* what, bool& prepended,
                                              std::optional<double> declination_rad = std::nullopt);

/// The bore path of `stations` under `model` at the site `reference`, from `options.tie_on`,
/// and with a `plan` (two stations or more; may be empty) each station's deviation from it;
/// with `fixes` (coil fixes, may be empty) every station conditioned on them (fuse_fixes).
/// Throws ArgumentError for a tie-on beyond the first station or turning the bore round on
/// its way there, a fix outside the path; InputError (the model's file) for a term not finite
/// along the well.
BorePath compute_bore_path(const std::vector<BoreStation>& stations, const ErrorModel& model,
                           const SiteReference& reference, const BorePathOptions& options,
                           const std::vector<BoreStation>& plan = {}, const std::vector<PathFix>& fixes = {});

/// `path` (compute_bore_path's with the first fixes of `fixes`, the same model, reference,
/// options and plan) taken on to `stations`, its stations with more appended, and to the fixes
/// after its own (extend_fused_path: none before its last station): the survey computed again
/// (linear in the stations), the fused stations kept and the new ones conditioned from the
/// conditioning's state at the last one (ConditionedTail), the new stations' deviations from the
/// plan. Without new fixes what compute_bore_path gives for the same inputs; with them the
/// stations from the first new fix on and the end are conditioned on every fix, those before it
/// not yet (a fusion of the whole does that). Unset where `path` cannot be taken on so: fewer
/// stations, a fused path without its tail, a new fix behind its last station, fewer than half
/// the fixes kept.
std::optional<BorePath> extend_bore_path(const BorePath& path, const std::vector<BoreStation>& stations,
                                         const ErrorModel& model, const SiteReference& reference,
                                         const BorePathOptions& options, const std::vector<PathFix>& fixes = {});

}  // namespace hddcal
