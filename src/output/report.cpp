// The HTML report: the data as JSON, the page around it, Chart.js and report.js inlined.
#include "hddcal/output/report.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string_view>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/nonlinearity.hpp"
#include "hddcal/core/paper_table1.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/core/sensor_model.hpp"
#include "hddcal/estimation/step_prediction.hpp"
#include "hddcal/navigation/horizontal_ellipse.hpp"
#include "output/thermal_plot.hpp"

namespace hddcal {
namespace detail {
extern const unsigned char embedded_chartjs[], embedded_report_js[], embedded_report_css[];
extern const std::size_t embedded_chartjs_size, embedded_report_js_size, embedded_report_css_size;
}  // namespace detail

namespace {

void append(std::string& page, const unsigned char* bytes, std::size_t size) {
  page.append(reinterpret_cast<const char*>(bytes), size);
}

using json = nlohmann::ordered_json;

/// Table 1 is shown beside the result when the unit is the paper's: its triads, every angle
/// within this of the table (deg).
constexpr double kTable1Match_deg = 0.5;
/// Resolution of the expected curves (deg).
constexpr int kCurvePoints = 181;

json vec(const Eigen::Vector3d& v) { return json::array({v[0], v[1], v[2]}); }

json deg(const Eigen::Vector3d& rad) { return vec(rad * (180.0 / kPi)); }

const PaperTableRow* table1_row(const std::string& triad) {
  for (const auto& r : paper_table1())
    if (triad == r.triad) return &r;
  return nullptr;
}

bool is_paper_unit(const Calibration& cal) {
  if (cal.triads.size() != paper_table1().size()) return false;
  for (const auto& t : cal.triads) {
    const PaperTableRow* r = table1_row(t.triad.name);
    if (!r || ((t.angles_rad * (180.0 / kPi)) - r->misalignment_deg).cwiseAbs().maxCoeff() > kTable1Match_deg)
      return false;
  }
  return true;
}

json calibration_json(const Calibration& cal) {
  json j;
  j["method"] = to_string(cal.method);
  const bool paper_unit = is_paper_unit(cal);
  j["table1"] = paper_unit;
  j["table1_note"] = paper_unit ? fmt::format("Table 1 of Zikmund & Včelák is shown because every angle is within {}° "
                                              "of it: this is the paper's unit or a simulation of it.",
                                              kTable1Match_deg)
                                : "";
  json triads = json::array();
  for (const auto& t : cal.triads) {
    json r;
    r["name"] = t.triad.name;
    r["unit"] = t.triad.unit();
    r["angles_deg"] = deg(t.angles_rad);
    r["sigma_deg"] = t.sigma_rad() ? deg(*t.sigma_rad()) : json(nullptr);
    r["offset"] = vec(t.offset);
    r["offset_sigma"] = t.offset_sigma() ? vec(*t.offset_sigma()) : json(nullptr);
    r["noise_sigma"] = t.noise_sigma;
    r["residual_rms"] = t.residual_rms;
    r["field_W"] = t.field_W ? vec(*t.field_W) : json(nullptr);
    const PaperTableRow* row = paper_unit ? table1_row(t.triad.name) : nullptr;
    r["table1_deg"] = row ? vec(row->misalignment_deg) : json(nullptr);
    triads.push_back(r);
  }
  j["triads"] = triads;
  j["tilt_deg"] = cal.tilt_deg ? json::array({(*cal.tilt_deg)[0], (*cal.tilt_deg)[1]}) : json(nullptr);
  json flags = json::array();
  for (const auto& f : cal.flags) flags.push_back({{"code", f.name()}, {"message", f.message}});
  j["flags"] = flags;
  j["solver"] = {{"iterations", cal.solver.iterations}, {"residuals", cal.solver.residuals}, {"parameters", cal.solver.parameters}};
  return j;
}

/// Angle (deg) of every step of a rotation for the plots: fitted where the method fits step
/// angles, else nominal, else equal division of the turn.
std::vector<double> plot_angles(const Calibration& cal, const Recording& rec, StepKind r, std::string* source) {
  const auto idx = rec.steps_of(r);
  // Each step's fitted angle is kept with its step fit.
  if (cal.step_fits.size() == rec.steps.size()) {
    std::vector<double> a;
    for (auto i : idx)
      if (cal.step_fits[i].angle_deg) a.push_back(*cal.step_fits[i].angle_deg);
    if (a.size() == idx.size()) {
      if (cal.model == Model::Rotations) {
        *source = "fitted";  // unwrapped along the turn
        return a;
      }
      for (double& v : a) v = v < 0 ? v + 360.0 : v;
      *source = "fitted (general model: roll groups at their own pointings, shown together)";
      return a;
    }
  }
  std::vector<double> a;
  bool nominal = true;
  for (auto i : idx) nominal &= rec.steps[i].nominal_deg.has_value();
  *source = nominal ? "nominal" : "equal division (no angles recorded)";
  for (std::size_t s = 0; s < idx.size(); ++s)
    a.push_back(nominal ? *rec.steps[idx[s]].nominal_deg : 360.0 * static_cast<double>(s) / static_cast<double>(idx.size()));
  return a;
}

json turns_json(const Calibration& cal, const Recording& rec) {
  const Eigen::Vector2d tilt = cal.tilt_deg ? turntable_tilt_rad(*cal.tilt_deg) : Eigen::Vector2d::Zero();
  json turns = json::array();
  for (StepKind r : {StepKind::Roll, StepKind::Azimuth}) {
    const auto idx = rec.steps_of(r);
    if (idx.empty()) continue;
    std::string angle_source;
    const std::vector<double> angles = plot_angles(cal, rec, r, &angle_source);
    auto field_H = [&](double angle_deg, const Eigen::Vector3d& f_W) {
      return r == StepKind::Roll ? roll_field_H(deg2rad(angle_deg), f_W)
                                 : azimuth_field_H(deg2rad(angle_deg), tilt[0], tilt[1], f_W);
    };
    json turn;
    turn["rotation"] = to_string(r);
    turn["axis"] = r == StepKind::Roll ? 0 : 2;  // the component the turn leaves constant
    turn["angle_source"] = angle_source;
    json triads = json::array();
    for (std::size_t k = 0; k < rec.triads.size(); ++k) {
      const TriadCalibration& t = cal.triad(rec.triads[k].name);
      json tr;
      tr["name"] = t.triad.name;
      tr["unit"] = t.triad.unit();
      tr["offset"] = vec(t.offset);
      json a = json::array(), raw = json::array(), corrected = json::array();
      for (std::size_t s = 0; s < idx.size(); ++s) {
        const Eigen::Vector3d& m = rec.steps[idx[s]].readings[k];
        a.push_back(angles[s]);
        raw.push_back(vec(m));
        corrected.push_back(vec(t.to_housing(m)));
      }
      tr["steps"] = {{"angle_deg", a}, {"raw", raw}, {"corrected", corrected}};
      // Expected curves need one pointing for the whole turn: the rotations model's.
      if (t.field_W && cal.model != Model::General) {
        json ca = json::array(), craw = json::array(), cexp = json::array();
        for (int i = 0; i < kCurvePoints; ++i) {
          const double angle = 360.0 * i / (kCurvePoints - 1);
          const Eigen::Vector3d f_H = field_H(angle, *t.field_W);
          ca.push_back(angle);
          cexp.push_back(vec(f_H));
          craw.push_back(vec(sensor_reading(t.angles_rad.data(), t.offset.data(), f_H)));
        }
        tr["curve"] = {{"angle_deg", ca}, {"raw", craw}, {"expected_H", cexp}};
      } else {
        tr["curve"] = nullptr;
      }
      triads.push_back(tr);
    }
    turn["triads"] = triads;
    turns.push_back(turn);
  }
  return turns;
}

/// Each non-linear triad's fitted correction per axis: its Legendre part N_i(v) over the full
/// scale ±s, with a 2σ band from the coefficients' σ (their correlations neglected: the
/// Legendre terms are orthogonal over uniformly spread readings); the cross-coupling
/// coefficients with their σ; and, at the recording's offset-free readings, the whole
/// correction u_i − v_i (the cross-coupling included: it depends on the partner axis too).
json nonlinearity_json(const Calibration& cal, const Recording* rec) {
  json out = json::array();
  for (std::size_t k = 0; k < cal.triads.size(); ++k) {
    const TriadCalibration& t = cal.triads[k];
    if (!t.nonlinearity) continue;
    const AxisNonlinearity& nl = *t.nonlinearity;
    json tr;
    tr["name"] = t.triad.name;
    tr["unit"] = t.triad.unit();
    tr["degree"] = nl.shape.degree;
    tr["scale"] = nl.scale;
    if (nl.shape.cross != 0) {
      json cross = json::array();
      for (int axis = 0; axis < 3; ++axis)
        cross.push_back({{"partner", kAxisNames[static_cast<std::size_t>(cross_partner(axis, nl.shape.cross))]},
                         {"e", nl.coefficients[static_cast<std::size_t>(cross_index(axis))]},
                         {"sigma", nl.sigma[static_cast<std::size_t>(cross_index(axis))]}});
      tr["cross"] = cross;
    }
    const auto in_rec = rec ? std::find_if(rec->triads.begin(), rec->triads.end(),
                                           [&](const Triad& r) { return r.name == t.triad.name; })
                            : std::vector<Triad>::const_iterator{};
    // Per axis, the recording's offset-free readings and the whole correction u − v there.
    std::array<json, 3> readings{json::array(), json::array(), json::array()}, total = readings;
    if (rec && in_rec != rec->triads.end())
      for (const auto& s : rec->steps) {
        const Eigen::Vector3d off = s.readings[static_cast<std::size_t>(in_rec - rec->triads.begin())] - t.offset;
        const Eigen::Vector3d n_v = nl.linearise(off) - off;
        for (std::size_t axis = 0; axis < 3; ++axis) readings[axis].push_back(off[axis]), total[axis].push_back(n_v[axis]);
      }
    json axes = json::array();
    for (int axis = 0; axis < 3; ++axis) {
      json v = json::array(), n = json::array(), band = json::array();
      for (int i = 0; i < kCurvePoints; ++i) {
        const double x = -1.0 + 2.0 * i / (kCurvePoints - 1);
        double var = 0.0;
        for (int d = 2; d <= nl.shape.degree; ++d) {
          const double term = nl.scale * nl.sigma[static_cast<std::size_t>(nonlinear_index(axis, d))] * legendre(d, x);
          var += term * term;
        }
        v.push_back(x * nl.scale);
        n.push_back(nl.correction(axis, x * nl.scale));
        band.push_back(2.0 * std::sqrt(var));
      }
      const auto a = static_cast<std::size_t>(axis);
      axes.push_back({{"v", v}, {"correction", n}, {"band", band}, {"readings", readings[a]}, {"total", total[a]}});
    }
    tr["axes"] = axes;
    out.push_back(tr);
  }
  return out;
}

json residuals_json(const Calibration& cal, const Recording& rec, double outlier_sigma) {
  json j;
  j["threshold_sigma"] = outlier_sigma;
  if (cal.model == Model::General) {
    j["available"] = false;
    j["note"] = "the general model's residuals are listed per step in the calibration JSON (steps[].residual_sigma, weight, outlier); "
                "the outliers are among the flags above";
    return j;
  }
  std::vector<StepPrediction> pred;
  try {
    pred = predict_steps(cal, rec);
  } catch (const ArgumentError& e) {
    j["available"] = false;
    j["note"] = e.what();
    return j;
  }
  j["available"] = true;
  json triads = json::array();
  std::size_t outliers = 0;
  for (std::size_t k = 0; k < rec.triads.size(); ++k) {
    const TriadCalibration& t = cal.triad(rec.triads[k].name);
    const double sigma = t.noise_sigma > 0 ? t.noise_sigma : 1.0;
    json steps = json::array();
    for (StepKind r : {StepKind::Roll, StepKind::Azimuth})
      for (auto i : rec.steps_of(r)) {
        const Eigen::Vector3d w = (rec.steps[i].readings[k] - pred[i].reading[k]) / sigma;
        const bool outlier = w.norm() > outlier_sigma;
        outliers += outlier;
        steps.push_back({{"rotation", to_string(r)},
                         {"index", rec.steps[i].index},
                         {"line", rec.steps[i].line},
                         {"r", vec(w)},
                         {"norm", w.norm()},
                         {"outlier", outlier}});
      }
    triads.push_back({{"name", t.triad.name}, {"unit", t.triad.unit()}, {"sigma", sigma}, {"steps", steps}});
  }
  j["triads"] = triads;
  j["outliers"] = outliers;
  return j;
}

json ellipse_polygon(const Eigen::Vector2d& centre, const Eigen::Matrix2d& cov, int n = 48);

/// The plan view's 95 % ellipse of a position (N) and its covariance: x = east, y = north.
json plan_ellipse(const Eigen::Vector3d& x_N, const Eigen::Matrix3d& c) {
  Eigen::Matrix2d en;
  en << c(1, 1), c(1, 0), c(0, 1), c(0, 0);
  return ellipse_polygon({x_N.y(), x_N.x()}, en);
}

json tracking_json(const ReportTracking& t) {
  json j;
  j["title"] = t.title;
  j["value_label"] = t.value_label;
  json series = json::array();
  for (const auto& s : t.error_vs_range) {
    if (s.range_m.size() != s.value_m.size())
      throw ArgumentError("report: tracking series '" + s.name + "' has ranges and values of different lengths");
    if (!s.sigma_m.empty() && s.sigma_m.size() != s.range_m.size())
      throw ArgumentError("report: tracking series '" + s.name + "' has σ and ranges of different lengths");
    series.push_back({{"name", s.name}, {"range_m", s.range_m}, {"value_m", s.value_m}, {"sigma_m", s.sigma_m}});
  }
  j["series"] = series;
  auto points = [](const std::vector<Eigen::Vector3d>& v) {
    json a = json::array();
    for (const auto& p : v) a.push_back(vec(p));
    return a;
  };
  j["positions_N"] = points(t.positions_N);
  j["truth_N"] = points(t.truth_N);
  json ellipses = json::array();
  if (!t.covariance_N.empty()) {
    if (t.covariance_N.size() != t.positions_N.size())
      throw ArgumentError("report: one covariance per located position is needed");
    for (std::size_t k = 0; k < t.positions_N.size(); ++k) ellipses.push_back(plan_ellipse(t.positions_N[k], t.covariance_N[k]));
  }
  j["ellipses"] = ellipses;
  return j;
}

/// The 95 % ellipse of a 2 × 2 covariance about `centre`, as a closed polygon of `n` points.
json ellipse_polygon(const Eigen::Vector2d& centre, const Eigen::Matrix2d& cov, int n) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  const Eigen::Vector2d ax = es.eigenvalues().cwiseMax(0.0).cwiseSqrt() * std::sqrt(kChi2Horizontal95);
  json poly = json::array();
  for (int i = 0; i <= n; ++i) {
    const double t = 2 * kPi * i / n;
    const Eigen::Vector2d p = centre + es.eigenvectors() * Eigen::Vector2d(ax[0] * std::cos(t), ax[1] * std::sin(t));
    poly.push_back({p[0], p[1]});
  }
  return poly;
}

/// The straight line entry–exit a driller reads the path against: from `from` to `to`, with
/// the horizontal direction to its right and the direction up square to it (N, E, down).
struct ChordFrame {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero(), right = Eigen::Vector3d::UnitY(), up = -Eigen::Vector3d::UnitZ();
  ChordFrame(const Eigen::Vector3d& from, const Eigen::Vector3d& to) : origin(from) {
    const Eigen::Vector3d a = to - from;
    if (std::hypot(a.x(), a.y()) < 1e-9 || a.norm() < 1e-9) return;
    const Eigen::Vector3d along = a.normalized();
    right = Eigen::Vector3d(-along.y(), along.x(), 0.0).normalized();
    up = right.cross(along);  // N, E, D right-handed: right × along points up
  }
};

/// A path's stations and its 95 % ellipses at `every`-th station and the last: plan view
/// (east, north) and the vertical section (along `u`, down); per station its offset to the right
/// of and above the chord, with the 95 % half-width of each (1.96σ along it).
void path_series(json& j, const std::string& prefix, const std::vector<double>& md, const std::vector<Eigen::Vector3d>& x,
                 const std::vector<Eigen::Matrix3d>& c, const Eigen::Vector3d& u, std::size_t ellipses,
                 const ChordFrame& chord, const std::vector<PlanDeviation>& plan) {
  const std::size_t n = x.size();
  auto section = [&](const Eigen::Vector3d& v) { return Eigen::Vector2d(u.dot(v), v.z()); };
  json st = json::array(), plan_view = json::array(), vertical = json::array();
  constexpr double kNormal95 = 1.959963984540054;  // two-sided 95 % of a normal
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d d = x[k] - chord.origin;
    const double sr = std::sqrt(std::max(0.0, chord.right.dot(c[k] * chord.right)));
    const double su = std::sqrt(std::max(0.0, chord.up.dot(c[k] * chord.up)));
    json row = {{"md", md[k]}, {"n", x[k].x()}, {"e", x[k].y()}, {"s", section(x[k])[0]}, {"v", x[k].z()},
                {"right", chord.right.dot(d)}, {"right95", kNormal95 * sr}, {"up", chord.up.dot(d)},
                {"up95", kNormal95 * su}};
    if (k < plan.size()) {  // against the plan: right of it and above it (its high side)
      row["right"] = plan[k].right_m, row["right95"] = kNormal95 * plan[k].sigma_right_m;
      row["up"] = plan[k].high_m, row["up95"] = kNormal95 * plan[k].sigma_high_m;
    }
    st.push_back(row);
  }
  const std::size_t every = std::max<std::size_t>(1, (n - 1) / std::max<std::size_t>(1, ellipses));
  Eigen::Matrix<double, 2, 3> J;
  J << u.transpose(), 0, 0, 1;
  for (std::size_t k = every; k < n; k += every) {
    const std::size_t i = (k + every >= n) ? n - 1 : k;  // the last station always
    plan_view.push_back({{"md", md[i]}, {"points", plan_ellipse(x[i], c[i])}});
    vertical.push_back({{"md", md[i]}, {"points", ellipse_polygon(section(x[i]), J * c[i] * J.transpose())}});
    if (i == n - 1) break;
  }
  j[prefix + "stations"] = st;
  j[prefix + "plan_ellipses"] = plan_view;
  j[prefix + "section_ellipses"] = vertical;
}

json path_json(const ReportPath& p) {
  const std::size_t n = p.positions_N.size();
  if (n < 2 || p.md_m.size() != n || p.covariance_N.size() != n)
    throw ArgumentError("report: a bore path needs two stations or more, each with its md and covariance");
  if (!p.fused_N.empty() && (p.fused_N.size() != n || p.fused_covariance_N.size() != n))
    throw ArgumentError("report: a fused path needs a position and covariance per station");
  // The vertical section's azimuth: from the first station to the last.
  const Eigen::Vector3d d = p.positions_N.back() - p.positions_N.front();
  const double az = std::hypot(d.x(), d.y()) > 1e-9 ? std::atan2(d.y(), d.x()) : 0.0;
  const Eigen::Vector3d u(std::cos(az), std::sin(az), 0.0);
  json j;
  j["title"] = p.title;
  j["section_azimuth_deg"] = std::fmod(rad2deg(az) + 360.0, 360.0);
  const std::vector<Eigen::Vector3d>& best = p.fused_N.empty() ? p.positions_N : p.fused_N;
  const ChordFrame chord(best.front(), best.back());
  path_series(j, "", p.md_m, p.positions_N, p.covariance_N, u, p.ellipses, chord, p.plan_deviation);
  if (!p.fused_N.empty())
    path_series(j, "fused_", p.md_m, p.fused_N, p.fused_covariance_N, u, p.ellipses, chord, p.fused_plan_deviation);
  j["against"] = p.plan_deviation.empty() ? "the line entry–exit" : "the plan";
  json plan = json::array(), coils = json::array();
  for (const auto& x : p.plan_N) plan.push_back({{"n", x.x()}, {"e", x.y()}, {"s", u.dot(x)}, {"v", x.z()}});
  for (const auto& c : p.coils)
    coils.push_back({{"md", c.md_m}, {"n", c.position_N.x()}, {"e", c.position_N.y()}, {"s", u.dot(c.position_N)},
                     {"v", c.position_N.z()}, {"used", c.used}, {"normalised", c.normalised}});
  j["plan"] = plan;
  j["coils"] = coils;
  return j;
}

json run_json(const ReportRun& r) {
  if (!r.run || r.run->interference.empty())
    throw ArgumentError("report: a survey run's page needs its interference estimate");
  const SurveyRun& run = *r.run;
  json j;
  j["title"] = r.title;
  json before = json::array(), after = json::array();
  for (std::size_t i = 0; i < run.stations.size(); ++i) {
    const double x = i < r.md_m.size() ? r.md_m[i] : static_cast<double>(i);
    const SurveyStation& a = run.stations[i].station;
    const SurveyStation& b = run.stations[i].uncorrected ? *run.stations[i].uncorrected : a;
    auto point = [&](const SurveyStation& s) {
      return json{{"x", x}, {"db", s.field_error_nT ? json(*s.field_error_nT) : json()},
                  {"ddip", s.dip_error_deg ? json(*s.dip_error_deg) : json()},
                  {"daz", rad2deg(wrap_pi(s.orientation.azimuth - b.orientation.azimuth))}};
    };
    before.push_back(point(b));
    after.push_back(point(a));
  }
  j["x_label"] = r.md_m.empty() ? "station" : "measured depth (m)";
  j["before"] = before;
  j["after"] = after;
  json terms = json::array();
  for (const auto& t : run.interference.terms)
    terms.push_back({{"name", t.name}, {"unit", t.unit}, {"value", t.value}, {"sigma", t.sigma},
                     {"prior", t.prior_sigma}, {"determined", t.determined}, {"why", t.why}});
  j["mode"] = to_string(run.interference.mode);
  j["terms"] = terms;
  json rejected = json::array();
  for (const auto& st : run.interference.stations)
    if (st.rejected) rejected.push_back({{"station", st.label}, {"residual_sigma", st.residual_sigma}});
  j["rejected"] = rejected;
  j["notes"] = run.interference.notes;
  return j;
}

/// JSON inside <script>: every "<" (which can only stand inside a JSON string) as \u003c, so
/// that no text from the input can end the element or open a comment or a script in it.
std::string script_safe(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    if (c == '<') out += "\\u003c";
    else out += c;
  }
  return out;
}

std::string html_escape(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

json meeting_json(const ReportMeeting& m) {
  const Eigen::Vector3d u(std::cos(m.a_azimuth_rad), std::sin(m.a_azimuth_rad), 0.0);
  const auto point = [&](const Eigen::Vector3d& x) { return json{{"n", x.x()}, {"e", x.y()}, {"s", u.dot(x)}, {"v", x.z()}}; };
  json j, a = json::array(), b = json::array(), coils = json::array();
  for (const auto& x : m.a_N) a.push_back(point(x));
  for (const auto& x : m.b_N) b.push_back(point(x));
  for (std::size_t f = 0; f < m.coil_N.size(); ++f) {
    json c = point(m.coil_N[f]);
    c["used"] = f < m.used.size() ? static_cast<bool>(m.used[f]) : true;
    coils.push_back(c);
  }
  const Eigen::Vector3d b_end = m.a_end_N + m.b_minus_a;
  Eigen::Matrix<double, 2, 3> J;
  J << u.transpose(), 0, 0, 1;
  j["a"] = a, j["b"] = b, j["coils"] = coils, j["b_end"] = point(b_end);
  j["plan_ellipse"] = plan_ellipse(b_end, m.covariance);
  j["section_ellipse"] = ellipse_polygon(Eigen::Vector2d(u.dot(b_end), b_end.z()), J * m.covariance * J.transpose(), 48);
  j["section_azimuth_deg"] = std::fmod(rad2deg(m.a_azimuth_rad) + 360.0, 360.0);
  j["words"] = m.words;
  json numbers = json::array(), fixes = json::array();
  for (const auto& [label, value] : m.numbers) numbers.push_back({label, value});
  for (const auto& f : m.fixes)
    fixes.push_back({{"md_a_m", f.md_a_m}, {"md_b_m", f.md_b_m}, {"used", f.used}, {"normalised", f.normalised},
                     {"offset_m", f.offset_m}});
  j["numbers"] = numbers, j["fixes"] = fixes;
  return j;
}

/// At most this many points of a well on the page (a 10,000-station well thinned evenly; the
/// closest approach's own points are added exactly).
constexpr std::size_t kMaxSeparationPoints = 2000;

json well_points(const WellArcs& w, const Eigen::Vector3d& u) {
  json a = json::array();
  const std::size_t n = w.position_N.size(), step = std::max<std::size_t>(1, n / kMaxSeparationPoints);
  for (std::size_t k = 0; k < n; k += step) {
    const auto& x = w.position_N[k];
    a.push_back({{"n", x.x()}, {"e", x.y()}, {"s", u.dot(x)}, {"v", x.z()}});
  }
  if (n && (n - 1) % step) {
    const auto& x = w.position_N.back();
    a.push_back({{"n", x.x()}, {"e", x.y()}, {"s", u.dot(x)}, {"v", x.z()}});
  }
  return a;
}

/// One well's point at the closest approach: plan and section coordinates and 95 % ellipses.
json closest_point(const WellPoint& p, const Eigen::Vector3d& u) {
  Eigen::Matrix<double, 2, 3> J;
  J << u.transpose(), 0, 0, 1;
  const Eigen::Vector3d& x = p.position_N;
  return {{"n", x.x()},
          {"e", x.y()},
          {"s", u.dot(x)},
          {"v", x.z()},
          {"md", p.md_m},
          {"plan_ellipse", plan_ellipse(x, p.covariance_N)},
          {"section_ellipse", ellipse_polygon(Eigen::Vector2d(u.dot(x), x.z()), J * p.covariance_N * J.transpose(), 48)}};
}

json separation_json(const ReportSeparation& s) {
  json j{{"reference", s.reference_name},   {"stop_below", s.stop_below}, {"caution_below", s.caution_below},
         {"unit", s.depth_unit},            {"offsets", json::array()}};
  const SeparationRow* least = nullptr;
  const ReportSeparation::Offset* least_offset = nullptr;
  for (const auto& o : s.offsets) {
    json rows = json::array();
    for (const auto& r : o.rows) {
      rows.push_back({{"md", r.md_m * s.m_to_depth_unit}, {"sf", r.separation_factor}, {"level", to_string(r.level)},
                      {"distance", r.distance_m}, {"clearance", r.clearance_m}, {"hs", r.highside_deg},
                      {"kind", r.kind == SeparationRow::Kind::Station ? "station" : "minimum"}});
      if (!least || r.separation_factor < least->separation_factor) least = &r, least_offset = &o;
    }
    j["offsets"].push_back({{"name", o.name}, {"rows", rows}});
  }
  if (!least) throw ArgumentError("report: a separation without rows");
  j["least"] = {{"offset", least_offset->name}, {"md", least->md_m * s.m_to_depth_unit}, {"sf", least->separation_factor},
                {"level", to_string(least->level)}, {"distance", least->distance_m}, {"clearance", least->clearance_m},
                {"direction", least->direction}, {"offset_md", least->offset_md_m}};
  // Plan and section at the least SF of all: the section along the reference's direction there.
  const WellPoint pr = well_point(least_offset->reference, least->md_m);
  const WellPoint po = well_point(least_offset->offset, least->offset_md_m);
  Eigen::Vector3d u(pr.tangent_N.x(), pr.tangent_N.y(), 0.0);
  u = u.norm() > 1e-9 ? Eigen::Vector3d(u / u.norm()) : Eigen::Vector3d::UnitX();
  j["section_azimuth_deg"] = std::fmod(rad2deg(std::atan2(u.y(), u.x())) + 360.0, 360.0);
  j["reference_points"] = well_points(least_offset->reference, u);
  j["wells"] = json::array();
  for (const auto& o : s.offsets) j["wells"].push_back({{"name", o.name}, {"points", well_points(o.offset, u)}});
  j["closest"] = {{"reference", closest_point(pr, u)}, {"offset", closest_point(po, u)}};
  return j;
}

}  // namespace

json certificate_json(const ReportCertificate& c) {
  json j{{"unit", c.unit},       {"record", c.record_id}, {"date", c.date}, {"procedure_sha256", c.procedure_sha256},
         {"method", c.method}, {"flags", c.flags},      {"history", json::array()}};
  j["temperature_c"] = c.temperature_c ? json(*c.temperature_c) : json(nullptr);
  for (const auto& h : c.history)
    j["history"].push_back({{"name", h.name}, {"unit", h.unit}, {"record", h.record_id}, {"date", h.date}, {"value", h.value},
                            {"sigma", h.sigma}});
  return j;
}

std::string report_html(const ReportInput& in) {
  json data;
  data["title"] = in.title;
  data["generated"] = in.generated;
  if (in.calibration) {
    data["calibration"] = calibration_json(*in.calibration);
    if (const json nl = nonlinearity_json(*in.calibration, in.recording); !nl.empty()) data["nonlinearity"] = nl;
    if (in.calibration->thermal) data["thermal"] = detail::thermal_plot_json(*in.calibration, in.thermal_recording);
    if (in.recording) {
      for (const auto& t : in.recording->triads)
        if (!in.calibration->find(t.name))
          throw ArgumentError("report: the calibration has no triad " + t.name + " of the recording " + in.recording->source);
      data["source"] = in.recording->source;
      data["turns"] = turns_json(*in.calibration, *in.recording);
      data["residuals"] = residuals_json(*in.calibration, *in.recording, in.outlier_sigma);
    }
  }
  if (in.certificate) data["certificate"] = certificate_json(*in.certificate);
  if (in.tracking) data["tracking"] = tracking_json(*in.tracking);
  if (in.path) data["path"] = path_json(*in.path);
  if (in.path && in.lead_with_path) data["lead"] = "path";
  if (in.path_b) data["path_b"] = path_json(*in.path_b);
  if (in.meeting) data["meeting"] = meeting_json(*in.meeting);
  if (in.run) data["run"] = run_json(*in.run);
  if (in.separation) data["separation"] = separation_json(*in.separation);

  std::string page;
  page.reserve(detail::embedded_chartjs_size + 200000);
  page += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  page += "<meta name=\"generator\" content=\"hddcal\">\n<title>" + html_escape(in.title) + "</title>\n<style>\n";
  append(page, detail::embedded_report_css, detail::embedded_report_css_size);
  page += "</style>\n<script>\n";
  append(page, detail::embedded_chartjs, detail::embedded_chartjs_size);
  page += "\n</script>\n</head>\n<body>\n<main id=\"report\"></main>\n";
  page += "<script type=\"application/json\" id=\"hddcal-data\">\n" + script_safe(data.dump()) + "\n</script>\n<script>\n";
  append(page, detail::embedded_report_js, detail::embedded_report_js_size);
  page += "\n</script>\n</body>\n</html>\n";
  return page;
}

}  // namespace hddcal
