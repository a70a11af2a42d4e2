// A survey tool's error model in the OWSG table layout (the ISCWSA MWD model and its kin),
// the site's reference data, and the survey stations it is applied to.
//
// Source: Williamson, "Accuracy prediction for directional measurement while drilling",
// SPE 67616 (2000): the error terms, their weighting functions and propagation modes;
// SPE 90408 for the misalignment terms; the ISCWSA error-model e-book and example workbooks
// (tests/data/iscwsa/) for Rev4 and Rev5.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace hddcal {

/// How an error term's value is shared between survey stations (SPE 67616 §"propagation").
enum class Propagation {
  Random,      ///< R: independent at every station
  Systematic,  ///< S: one value for a survey leg
  PerWell,     ///< W: one value for a well
  Global,      ///< G: one value for every well
};
const char* to_string(Propagation p);

/// One row of the model table: the error source, its 1σ magnitude and how its error
/// moves the measured depth D, inclination I and azimuth A (the weighting functions).
struct ErrorTerm {
  std::string code;         ///< the source's code (`MBZ`, `XYM3E`); unique in the model
  std::string description;
  std::string weighting;    ///< the weighting function's name (`Wt.Fn.`: MBZ, XCL, …)
  std::string reference;    ///< where the weighting function comes from (`Wt.Fn. Source`)
  std::string type;         ///< the table's `Type` (Depth, Sensor, AziRef, Align, …)
  std::string comment;      ///< the table's `Wt.Fn. Comment`
  double magnitude = 0.0;   ///< 1σ in SI units: m, 1/m, rad, m/s², nT, rad·nT or 1
  std::string unit;         ///< the table's unit of the magnitude, as written
  double magnitude_as_given = 0.0;  ///< in `unit`
  Propagation propagation = Propagation::Systematic;
  /// The weighting functions δD/ε (dimensionless or m), δI/ε and δA/ε (rad per unit of ε),
  /// as formula texts over the station's variables (error_model_variables()). Empty = 0.
  std::string depth, inclination, azimuth;
  /// Near vertical (inclination below the reference's limit) the position error per metre
  /// of course in north, east and vertical, replacing the weighting functions. All three
  /// empty: the term has no singularity and its weighting functions are used everywhere.
  std::string singular_north, singular_east, singular_vertical;
  std::size_t line = 0;     ///< the table's line of this term (for messages)
  /// The columns of its formula cells (depth, inclination, azimuth, singularity north, east,
  /// vertical; 0 where the table has none), for messages naming the cell.
  std::array<std::size_t, 6> formula_columns{};
  /// A correction the reader made to the row as printed (a known erratum), else empty.
  std::string erratum;
  bool has_singularity() const {
    return !singular_north.empty() || !singular_east.empty() || !singular_vertical.empty();
  }
};

/// The header of a model (`*.model-info.json`), where known.
struct ErrorModelInfo {
  std::string name;                         ///< "ISCWSA MWD Rev5"
  std::optional<double> revision;           ///< "Revision No" (5, 5.1)
  std::optional<double> tortuosity_rad_per_m;  ///< "Default Tortuosity (rad/m)", "XCL Tortuosity"
  std::string prefix;                       ///< the OWSG prefix ("A005Mc"), where given
  std::string long_name;                    ///< "OWSG MWD + IFR1", where given
  std::string application;                  ///< what the model is for, where given
};

struct ErrorModel {
  std::string source;  ///< the file it was read from
  std::vector<ErrorTerm> terms;
  ErrorModelInfo info;
};

/// The factor that turns a magnitude in `unit` (as the OWSG tables write it: m, ft, 1/m,
/// 1/ft, deg, rad, deg.nT, nT, m/s2, mg, -) into SI; gyro rates (deg/hr, deg/sqr(hr)) into
/// rad/hr and rad/√hr, the unit of EarthRate; unset for an unknown unit.
std::optional<double> error_model_unit_to_si(const std::string& unit);
/// The largest 1σ (in SI) a term of `unit` can plausibly have: a scale factor of 1 (100 %),
/// 1000 m of depth, 1/m, a half turn (π rad), 10⁵ nT (twice the Earth's field), 1 g of
/// gravity, π × 10⁵ rad·nT; unset for an unknown unit. Beyond it a table is broken, and its
/// covariances would overflow (1e160 m² squared).
std::optional<double> error_model_unit_limit_si(const std::string& unit);

/// The variables a weighting formula may read, in the order of their values:
/// Inc, AzT (true azimuth), AzM (magnetic), Az (the survey's azimuth, = AzT), Dip (rad),
/// BField (nT), Gfield (m/s²), MD, TVD (m), IncPrev, AzPrev (rad), MDPrev (m) of the previous
/// station, Lat (rad), Tortuosity (rad/m); and as the OWSG Set A sheets write them: Latitude
/// (= Lat), XCLTortuosity (= Tortuosity), RAD (π/180, a degree in rad) and EarthRate (the
/// Earth's rotation, 15.041°/hr, in rad/hr: the unit gyro rates are read in).
const std::vector<std::string>& error_model_variables();

/// The site's reference data (`*.reference.json`).
struct SiteReference {
  double latitude_rad = 0.0;
  double gravity_m_s2 = 9.80665;
  double field_nT = 50000.0;
  double dip_rad = 0.0;          ///< positive down
  double declination_rad = 0.0;  ///< true = magnetic + declination
  double convergence_rad = 0.0;  ///< true = grid + convergence
  bool grid_azimuth = false;     ///< "Azimuth Ref": GRID (else TRUE)
  bool feet = false;             ///< "Depth Units": ft (else m)
  double feet_to_m = 0.3048;
  double vertical_inc_limit_rad = 1.7453292519943295e-6;  ///< 0.0001°
  /// The reference's own 1σ where known (a model's error model: `Btotal sigma (nT)`, `Dip sigma
  /// (deg)`, `Declination sigma (deg)`); unset where the reference gives none.
  std::optional<double> field_sigma_nT, dip_sigma_rad, declination_sigma_rad;
  double depth_to_m() const { return feet ? feet_to_m : 1.0; }
};

/// A survey station: measured depth, inclination from the vertical and true azimuth.
struct BoreStation {
  double md_m = 0.0;
  double inclination_rad = 0.0;
  double azimuth_rad = 0.0;  ///< true, clockwise from North
  std::string md_text;       ///< the md as written in the input (its own units), for output
};

/// The sharpest bend a drill string takes: 30° per 30 m (short-radius drilling; HDD rods bend
/// a tenth of that). Below kMinCourseForDoglegM of course the limit stays at 3°, so that the
/// noise of stations close together is not taken for a bend.
inline constexpr double kMaxDoglegPer30mDeg = 30.0;
inline constexpr double kMinCourseForDoglegM = 3.0;
/// The dogleg (rad) of the course from `p` to `s`: the angle between their directions.
double course_dogleg_rad(const BoreStation& p, const BoreStation& s);
/// Whether the course from `p` to `s` bends beyond kMaxDoglegPer30mDeg (no drill string does).
bool course_beyond_dogleg_limit(const BoreStation& p, const BoreStation& s);

/// The point a path starts from (its tie-on): a station (measured depth, inclination, true
/// azimuth) and its position in the site's frame: north, east and true vertical depth (m).
/// For an HDD bore the entry point: md 0 at the surface, inclination 90° − the entry angle.
struct TieOn {
  BoreStation station;
  Eigen::Vector3d position_N = Eigen::Vector3d::Zero();  ///< north, east, TVD (m)
};

}  // namespace hddcal
