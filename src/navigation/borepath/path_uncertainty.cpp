#include "hddcal/navigation/borepath/path_uncertainty.hpp"

#include <fmt/format.h>

#include <array>
#include <cctype>
#include <cmath>
#include <numbers>
#include <algorithm>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/formula.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/navigation/borepath/bore_path.hpp"

namespace hddcal {

namespace {

using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;

/// The largest |value| of a weighting function taken: they are of order 1 (sines, 1/G, 1/B
/// in SI), a depth in m (MD, TVD) or a product of depths in m² (DSTG: MD × TVD); 10¹² m² is
/// 1000 km squared. A division by zero is far beyond (1/Cos(pi/2) = 1.6e16, or inf).
constexpr double kMaxWeighting = 1e12;


/// The values of error_model_variables() at one station.
enum Var { kInc, kAzT, kAzM, kAz, kDip, kBField, kGField, kMD, kTVD, kIncPrev, kAzPrev, kMDPrev, kLat, kTortuosity,
           kLatitude, kXclTortuosity, kRad, kEarthRate, kVars };
/// The Earth's rotation in rad/hr (15.041067°/hr, 7.2921159e-5 rad/s): gyro rates are read in rad/hr.
constexpr double kEarthRateRadPerHr = 7.2921159e-5 * 3600.0;

std::string csv_upper(std::string s) {
  for (auto& ch : s) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return s;
}

/// A formula that reads the previous station's direction: a course-length term's (XCL).
/// MDPrev alone does not make one: the published OWSG Set A sheets write the close-station
/// factor Max(1, sqrt(10/(MD−MDPrev))) into XYM3E/XYM4E, per-station terms.
bool reads_previous_direction(const Formula& f) { return f.uses("incprev") || f.uses("azprev"); }

/// Which way a course-length term acts, from its code's last letter.
struct CourseDirections {
  bool high = true, lateral = true;
};
CourseDirections course_directions(const std::string& code) {
  const char last = code.empty() ? ' ' : static_cast<char>(std::toupper(static_cast<unsigned char>(code.back())));
  if (last == 'H') return {true, false};
  if (last == 'L' || last == 'A') return {false, true};
  return {};
}

/// The Rev5 workbook's close-station rule for the XY misalignment terms XYM3E and XYM4E
/// (weighting functions XYM3L, XYM4L): their inclination and azimuth weights at a station are
/// multiplied by max(1, √(10 m / ΔMD)), ΔMD the course to the station in metres (the ISCWSA
/// Rev5 example workbooks' XYM3E and XYM4E sheets; not in the singular formulas near vertical).
/// A random misalignment drawn per station would vanish in the sum over many close stations;
/// the coefficient keeps the error per 10 m of hole what it is at the model's 10 m minimum
/// course. docs/model.md.
constexpr double kCloseStationCourseM = 10.0;
bool close_station_rule(const ErrorTerm& t) {
  // Written into the formulas already (the OWSG Set A sheets): not applied twice.
  for (const std::string* f : {&t.inclination, &t.azimuth})
    if (Formula(*f, error_model_variables()).uses("mdprev")) return false;
  for (const std::string& name : {csv_upper(t.code), csv_upper(t.weighting)})
    if (name == "XYM3E" || name == "XYM4E" || name == "XYM3L" || name == "XYM4L") return true;
  return false;
}

}  // namespace

bool turns_measured_attitude(const ErrorTerm& t) {
  const std::string type = csv_upper(t.type);
  if (!type.empty()) return type != "ALIGN" && type != "DEPTH";
  // No Type column: by the ISCWSA codes of the tool-in-hole and depth terms.
  const std::string code = csv_upper(t.code);
  for (const char* prefix : {"SAG", "XYM", "XCL", "DRF", "DSF", "DST", "DREF"})
    if (code.starts_with(prefix)) return false;
  return true;
}

namespace {

/// A term's compiled formulas.
struct CompiledTerm {
  Formula depth, inc, az, sn, se, sv;
  bool course_length = false, singular = false, close_stations = false;
  CourseDirections directions;
};

CompiledTerm compile(const ErrorTerm& t) {
  const auto& v = error_model_variables();
  CompiledTerm c{Formula(t.depth, v),          Formula(t.inclination, v),   Formula(t.azimuth, v),
                 Formula(t.singular_north, v), Formula(t.singular_east, v), Formula(t.singular_vertical, v),
                 false, false, close_station_rule(t), {}};
  c.course_length = csv_upper(t.weighting).starts_with("XCL") || reads_previous_direction(c.depth) ||
                    reads_previous_direction(c.inc) || reads_previous_direction(c.az);
  if (c.course_length) c.directions = course_directions(t.code);
  c.singular = t.has_singularity();
  return c;
}

}  // namespace

/// A weighting function's value `w` (formula `which`: depth, inclination, azimuth, singularity
/// north, east, vertical) at `station`, refused at its cell when not finite or of no plausible
/// size (a division by zero: 1/Cos(pi/2) = 1.6e16, 1/(AzT−AzT) = inf). `unguarded_vertical`: the
/// station is near vertical and the term has no singularity formulas (said in the message).
double checked_weight(double w, std::size_t which, const ErrorModel& model, const ErrorTerm& term,
                      const BoreStation& station, bool unguarded_vertical) {
  if (std::isfinite(w) && std::abs(w) <= kMaxWeighting) return w;
  static constexpr std::array<const char*, 6> names{"depth",           "inclination",      "azimuth",
                                                    "singularity north", "singularity east", "singularity vertical"};
  const std::string value = std::isnan(w) ? std::string("nan") : fmt::format("{:g}", w);
  throw InputError(model.source, term.line, term.formula_columns[which],
                   fmt::format("term {}: its {} formula is {} at md {}: not finite or beyond {:g}{}", excerpt(term.code),
                               names[which], value,
                               station.md_text.empty() ? fmt::format("{:g}", station.md_m) : station.md_text, kMaxWeighting,
                               unguarded_vertical ? " (near vertical; the term has no singularity formulas)" : ""));
}

void PathUncertaintyOptions::validate() const {
  if (!(tortuosity_rad_per_m >= 0 && tortuosity_rad_per_m <= 1.0))
    throw ArgumentError("the tortuosity must be a finite number of 0 to 1 rad/m");
  if (!origin_N.allFinite()) throw ArgumentError("path_uncertainty: the origin must be finite");
}

PathUncertaintyOptions options_for(const ErrorModel& model) {
  PathUncertaintyOptions o;
  if (model.info.tortuosity_rad_per_m) o.tortuosity_rad_per_m = *model.info.tortuosity_rad_per_m;
  if (model.info.revision) {
    o.first_course = *model.info.revision >= 5 ? FirstCourse::WholeCourse : FirstCourse::HalfWeight;
    return o;
  }
  bool course_terms = false;
  for (const auto& t : model.terms) course_terms = course_terms || compile(t).course_length;
  o.first_course = course_terms ? FirstCourse::WholeCourse : FirstCourse::HalfWeight;
  return o;
}

namespace {

/// What every term's errors share: per station the variables of the weighting formulas, the
/// tangent, high side and right, the course to it, whether it is near vertical, and the
/// derivatives of the courses' displacement by its (D, I, A): A_k = ∂Δr_k/∂p_k,
/// B_k = ∂Δr_{k+1}/∂p_k.
struct PathLinearization {
  std::vector<std::array<double, kVars>> vars;
  std::vector<Vec3> t, high, right;
  std::vector<double> course;  ///< course[k] = D_k − D_{k−1}
  std::vector<bool> vertical;
  std::vector<Mat3> A, B;
  double course_weight(std::size_t k, const PathUncertaintyOptions& o) const {
    // The first course's angular derivatives doubled for Rev5 (FirstCourse::WholeCourse).
    return (k == 1 && o.first_course == FirstCourse::WholeCourse) ? 2.0 : 1.0;
  }
};

void set_variables(PathLinearization& l, const std::vector<BoreStation>& st, const std::vector<double>& tvd,
                   const SiteReference& ref, const PathUncertaintyOptions& options) {
  const std::size_t n = st.size();
  l.vars.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    auto& v = l.vars[k];
    const std::size_t p = k > 0 ? k - 1 : 0;
    v[kInc] = st[k].inclination_rad;
    v[kAzT] = v[kAz] = st[k].azimuth_rad;
    v[kAzM] = st[k].azimuth_rad - ref.declination_rad;
    v[kDip] = ref.dip_rad;
    v[kBField] = ref.field_nT;
    v[kGField] = ref.gravity_m_s2;
    v[kMD] = st[k].md_m;
    v[kTVD] = tvd[k];
    v[kIncPrev] = st[p].inclination_rad;
    // The azimuth change within ±π, none after a vertical station (its azimuth is arbitrary).
    v[kAzPrev] = l.vertical[p] ? v[kAzT] : v[kAzT] - wrap_pi(st[k].azimuth_rad - st[p].azimuth_rad);
    v[kMDPrev] = st[p].md_m;
    v[kLat] = ref.latitude_rad;
    v[kTortuosity] = v[kXclTortuosity] = options.tortuosity_rad_per_m;
    v[kLatitude] = ref.latitude_rad;
    v[kRad] = std::numbers::pi / 180.0;
    v[kEarthRate] = kEarthRateRadPerHr;
  }
}

PathLinearization linearize(const std::vector<BoreStation>& st, const std::vector<double>& tvd,
                            const SiteReference& ref, const PathUncertaintyOptions& options) {
  const std::size_t n = st.size();
  PathLinearization l;
  l.t.resize(n), l.high.resize(n), l.right.resize(n), l.course.assign(n, 0.0), l.vertical.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double inc = st[k].inclination_rad, az = st[k].azimuth_rad;
    l.t[k] = bore_tangent(inc, az);
    l.high[k] = bore_high_side(inc, az);
    l.right[k] = bore_right(az);
    l.vertical[k] = inc < ref.vertical_inc_limit_rad;
    if (k > 0) l.course[k] = st[k].md_m - st[k - 1].md_m;
  }
  set_variables(l, st, tvd, ref, options);
  l.A.assign(n, Mat3::Zero()), l.B.assign(n, Mat3::Zero());
  for (std::size_t k = 0; k < n; ++k) {
    const double inc = st[k].inclination_rad, az = st[k].azimuth_rad;
    const Vec3 d_inc(std::cos(inc) * std::cos(az), std::cos(inc) * std::sin(az), -std::sin(inc));
    const Vec3 d_az(-std::sin(inc) * std::sin(az), std::sin(inc) * std::cos(az), 0.0);
    if (k > 0) {
      const double w = l.course_weight(k, options);
      l.A[k].col(0) = 0.5 * (l.t[k - 1] + l.t[k]);
      l.A[k].col(1) = 0.5 * l.course[k] * w * d_inc;
      l.A[k].col(2) = 0.5 * l.course[k] * w * d_az;
    }
    if (k > 0 && k + 1 < n) {
      l.B[k].col(0) = -0.5 * (l.t[k] + l.t[k + 1]);
      l.B[k].col(1) = 0.5 * l.course[k + 1] * d_inc;
      l.B[k].col(2) = 0.5 * l.course[k + 1] * d_az;
    }
  }
  return l;
}

/// A course-length term's error at station k (SPE 187249): the course's own direction error,
/// its length times the larger of the direction change and the tortuosity over the course,
/// across the bore.
Vec3 course_length_error(const CompiledTerm& c, double mag, const std::vector<BoreStation>& st,
                         const PathLinearization& l, const PathUncertaintyOptions& options, std::size_t k) {
  const double floor = options.tortuosity_rad_per_m * l.course[k];
  const double d_inc = std::abs(st[k].inclination_rad - st[k - 1].inclination_rad);
  const double d_lat = l.vertical[k - 1] ? 0.0
                                         : std::abs(std::sin(st[k].inclination_rad) *
                                                    wrap_pi(st[k].azimuth_rad - st[k - 1].azimuth_rad));
  Vec3 d = Vec3::Zero();
  if (c.directions.high) d += std::max(d_inc, floor) * l.high[k];
  if (c.directions.lateral) d += std::max(d_lat, floor) * l.right[k];
  return mag * l.course[k] * d;
}

/// One term's errors at every station.
PathTermErrors term_errors(const ErrorTerm& term, const ErrorModel& model, const std::vector<BoreStation>& st,
                           const PathLinearization& l, const PathUncertaintyOptions& options) {
  const std::size_t n = st.size();
  const CompiledTerm c = compile(term);
  const double mag = term.magnitude;
  const bool attitude = turns_measured_attitude(term);
  const auto weight = [&](const Formula& f, std::size_t which, std::span<const double> v, std::size_t k) {
    return checked_weight(f.evaluate(v), which, model, term, st[k], l.vertical[k] && !c.singular);
  };
  PathTermErrors out{term.code, term.propagation, std::vector<Vec3>(n, Vec3::Zero()), std::vector<Vec3>(n, Vec3::Zero()),
                     std::vector<Vec3>(n, Vec3::Zero())};
  auto& e = out.e;
  auto& e_star = out.e_star;
  for (std::size_t k = 1; k < n; ++k) {  // the tie-on (k = 0) carries no error of this survey
    const std::span<const double> v(l.vars[k]);
    if (c.course_length) {
      e[k] = e_star[k] = course_length_error(c, mag, st, l, options, k);
    } else if (c.singular && l.vertical[k]) {
      // Near vertical: the singularity formulas give the error per metre of course.
      const Vec3 s(weight(c.sn, 3, v, k), weight(c.se, 4, v, k), weight(c.sv, 5, v, k));
      const double w = l.course_weight(k, options);
      const double next = k + 1 < n ? l.course[k + 1] : 0.0;
      e_star[k] = mag * 0.5 * w * l.course[k] * s;
      e[k] = mag * 0.5 * (w * l.course[k] + next) * s;
    } else {
      Vec3 eps = mag * Vec3(weight(c.depth, 0, v, k), weight(c.inc, 1, v, k), weight(c.az, 2, v, k));
      if (c.close_stations) eps.tail<2>() *= std::max(1.0, std::sqrt(kCloseStationCourseM / l.course[k]));
      e_star[k] = l.A[k] * eps;
      e[k] = (l.A[k] + l.B[k]) * eps;
      if (attitude) out.omega[k] = eps[1] * l.right[k] + eps[2] * Vec3::UnitZ();
    }
    if (!e[k].allFinite() || !e_star[k].allFinite())
      throw InputError(model.source, term.line, 0,
                       fmt::format("term {}: its error is not finite at md {} (a formula singular there, and the "
                                   "term has no singularity formulas)",
                                   term.code, st[k].md_text.empty() ? fmt::format("{}", st[k].md_m) : st[k].md_text));
  }
  return out;
}

/// A term's covariance at every station from its errors: a random term's errors independent
/// per station, a systematic one's (per leg, well or all wells: in one survey leg the same)
/// one value shared by all.
std::vector<Mat3> term_covariance(const PathTermErrors& t) {
  const std::size_t n = t.e.size();
  std::vector<Mat3> cov(n, Mat3::Zero());
  if (t.propagation == Propagation::Random) {
    Mat3 sum = Mat3::Zero();
    for (std::size_t k = 0; k < n; ++k) {
      cov[k] = sum + t.e_star[k] * t.e_star[k].transpose();
      sum += t.e[k] * t.e[k].transpose();
    }
  } else {
    Vec3 sum = Vec3::Zero();
    for (std::size_t k = 0; k < n; ++k) {
      const Vec3 total = sum + t.e_star[k];
      cov[k] = total * total.transpose();
      sum += t.e[k];
    }
  }
  return cov;
}

/// The stations' positions from the origin, refusing what the propagation cannot take.
std::vector<Vec3> positions_of(const std::vector<BoreStation>& st, const PathUncertaintyOptions& options) {
  if (st.size() < 2) throw ArgumentError("path_uncertainty: at least two stations");
  options.validate();
  std::vector<Vec3> p = minimum_curvature(st);
  for (auto& x : p) x += options.origin_N;
  return p;
}

}  // namespace

std::vector<PathTermErrors> path_term_errors(const std::vector<BoreStation>& st, const ErrorModel& model,
                                             const SiteReference& ref, const PathUncertaintyOptions& options) {
  const std::vector<Vec3> p = positions_of(st, options);
  std::vector<double> tvd;
  for (const auto& x : p) tvd.push_back(x.z());
  const PathLinearization l = linearize(st, tvd, ref, options);
  std::vector<PathTermErrors> out;
  for (const auto& term : model.terms) out.push_back(term_errors(term, model, st, l, options));
  return out;
}

PathUncertainty path_uncertainty(const std::vector<BoreStation>& st, const ErrorModel& model,
                                 const SiteReference& ref, const PathUncertaintyOptions& options) {
  PathUncertainty out;
  out.position_N = positions_of(st, options);
  for (const auto& x : out.position_N) out.tvd_m.push_back(x.z());
  const PathLinearization l = linearize(st, out.tvd_m, ref, options);
  out.covariance_N.assign(st.size(), Mat3::Zero());
  for (const auto& term : model.terms) {
    std::vector<Mat3> cov = term_covariance(term_errors(term, model, st, l, options));
    for (std::size_t k = 0; k < st.size(); ++k) out.covariance_N[k] += cov[k];
    out.sources.push_back(term.code);
    if (options.per_source) out.source_covariance.push_back(std::move(cov));
  }
  return out;
}

}  // namespace hddcal
