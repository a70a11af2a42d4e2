// The separation of two wells (docs/intersect.md, "Separation of two wells"): how far a bore
// stays from an existing line (a pipeline, a cable duct, an earlier bore) given both positions'
// uncertainty, by ISCWSA's separation factor (the ISCWSA Collision Avoidance rule):
//
//   SF = (D − R_r − R_o − S_m) / (k √(σ_S² + σ_pa²)),   σ_S = √(uᵀ C_r u + uᵀ C_o u)
//
// with D the centre-to-centre distance from a reference station to the offset well's closest
// point, u its unit vector, C_r and C_o the two positions' covariances (the offset's
// interpolated at its closest point), R the hole radii, S_m the surface margin, σ_pa the
// project-ahead uncertainty and k the rule's multiple.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "hddcal/core/error_model.hpp"
#include "hddcal/navigation/borepath/path_pipeline.hpp"
#include "hddcal/navigation/borepath/well_arcs.hpp"

namespace hddcal {

struct SeparationOptions {
  double k = 3.5;            ///< the σ multiple
  double surface_margin_m = 0.3;
  double sigma_pa_m = 0.5;   ///< project-ahead uncertainty (m)
  double radius_reference_m = 0.0, radius_offset_m = 0.0;  ///< hole radii (m)
  /// The action levels: SF below `stop_below` is stop, below `caution_below` caution, else clear.
  double stop_below = 1.0, caution_below = 1.5;
  /// The reference is sampled along each course at most this far apart (m) before each local
  /// minimum of the SF is refined: a minimum narrower than this between two samples that both
  /// lie above it is the one a dense search could miss (docs/anticollision.md).
  double sample_m = 0.5;
  /// Throws ArgumentError for a k not > 0, a length not finite and ≥ 0, levels not
  /// 0 < stop ≤ caution, a sampling not in (0, 100] m.
  void validate() const;
};

/// What the crew does at a separation factor: stop drilling, drill on with care, or go on.
enum class SeparationLevel { Stop, Caution, Clear };
/// "stop", "caution", "clear".
const char* to_string(SeparationLevel level);

/// One point of the reference against the offset well.
struct SeparationRow {
  /// A reference station's row, or a local minimum of the SF between stations.
  enum class Kind { Station, Minimum } kind = Kind::Station;
  double md_m = 0.0;         ///< the reference's md (m)
  double offset_md_m = 0.0;  ///< the offset's closest point (m)
  double distance_m = 0.0;   ///< centre to centre
  double clearance_m = 0.0;  ///< edge to edge: the distance less both radii
  double sigma_s_m = 0.0;    ///< both positions' σ along the centre-to-centre line
  double separation_factor = 0.0;
  SeparationLevel level = SeparationLevel::Clear;
  /// The direction to the offset around the reference's axis, from its high side, clockwise
  /// looking down-hole (deg, [0, 360)): the travelling cylinder's clock.
  double highside_deg = 0.0;
  /// The offset above or below, left or right of the reference, for the crew ("below right").
  std::string direction;
};

/// The reference against the offset, both searched continuously along their arcs from their
/// tie-ons (docs/anticollision.md): at every reference station the offset's closest point on
/// all its arcs (its first course included), and between the stations each local minimum of
/// the SF (sampled every `sample_m`, then a golden-section search), as its own row; rows in md
/// order. Covariances linear in md between the points (zero at a tie-on).
std::vector<SeparationRow> separation(const WellArcs& reference, const WellArcs& offset, const SeparationOptions& options);

/// A sidetrack's parent well from its kick-off point on, as the reference for the sidetrack.
/// The clearance between a well and its sidetrack zeroes both wells' uncertainty at the
/// kick-off (common practice, which the ISCWSA standard set of clearance scenarios follows):
/// the parent's path is recomputed from there, tied on at the kick-off.
struct KickOff {
  /// The parent's stations from the kick-off on: the point at the kick-off's md first (a
  /// station of its own where the parent has one there; else on its course's arc, its md_text
  /// empty for the caller to write in its own units).
  std::vector<BoreStation> stations;
  TieOn tie_on;  ///< the kick-off point: its md, direction and position (N, m)
  std::size_t first = 0;  ///< the index in the parent's stations of the first one kept
};
/// The parent `stations` (positions `positions_N` from minimum_curvature and its tie-on) from
/// `kick_off_md_m` (m) on. Throws ArgumentError for a kick-off outside the parent's first to
/// last station.
KickOff kick_off(const std::vector<BoreStation>& stations, const std::vector<Eigen::Vector3d>& positions_N,
                 double kick_off_md_m);

/// One well against another, from their stations: each well's path from its tie-on under its
/// model at the site, and with `kick_off_md_m` (m; the offset a sidetrack of the reference from
/// there) the reference's path again from its kick-off, the rows from there on.
struct WellSeparation {
  std::vector<BoreStation> reference_stations;  ///< the rows' stations (from the kick-off, with one)
  std::vector<SeparationRow> rows;
  WellArcs reference, offset;  ///< both wells as the rows were computed on (for a page)
};
WellSeparation separate_wells(const std::vector<BoreStation>& reference, const ErrorModel& reference_model,
                              const TieOn& reference_tie_on, const std::vector<BoreStation>& offset,
                              const ErrorModel& offset_model, const TieOn& offset_tie_on, const SiteReference& site,
                              std::optional<double> kick_off_md_m, const SeparationOptions& options);

/// The reference well, from its stations under its model from its tie-on, against an as-built
/// line (its straight segments, each point's σ; polyline_arcs): the rows as separation's, the
/// offset's md the length along the line from its first point (m).
WellSeparation separate_from_line(const std::vector<BoreStation>& reference, const ErrorModel& model,
                                              const TieOn& tie_on, const SiteReference& site, const AsBuiltLine& line,
                                              const SeparationOptions& options);

/// The reference well against a path hddcal wrote (PATH.csv read back: its positions and
/// covariances as written, a fused path's included; no model).
WellSeparation separate_from_path(const std::vector<BoreStation>& reference, const ErrorModel& model,
                                              const TieOn& tie_on, const SiteReference& site, const WrittenPath& path,
                                              const SeparationOptions& options);

}  // namespace hddcal
