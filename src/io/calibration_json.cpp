// Calibration JSON (formats.md, "Calibration result"): the writer and the reader.
#include "hddcal/io/calibration_json.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>

#include <Eigen/LU>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <nlohmann/json.hpp>

#include "hddcal/core/calendar_date.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "io/csv.hpp"
#include "io/json_eigen.hpp"
#include "io/json_fields.hpp"
#include "io/json_input.hpp"

namespace hddcal {

namespace {

using ojson = nlohmann::ordered_json;
using detail::to_json_array;

ojson angles_json(const Eigen::Vector3d& rad) {
  return {{"azimuth", rad2deg(rad[0])}, {"pitch", rad2deg(rad[1])}, {"roll", rad2deg(rad[2])}};
}

ojson optional_json(const std::optional<double>& v) { return v ? ojson(*v) : ojson(nullptr); }

/// Covariance of [γ, δ, ε (deg), o_x, o_y, o_z (unit)].
ojson covariance_json(const Eigen::Matrix<double, 6, 6>& rad) {
  Eigen::Matrix<double, 6, 6> cov = rad;
  const double d = rad2deg(1.0);
  cov.topLeftCorner<3, 3>() *= d * d;
  cov.topRightCorner<3, 3>() *= d;
  cov.bottomLeftCorner<3, 3>() *= d;
  return {{"order", {"azimuth_deg", "pitch_deg", "roll_deg", "offset_x", "offset_y", "offset_z"}},
          {"matrix", to_json_array(cov)}};
}

ojson scalar_json(const TriadCalibration& t) {
  const Eigen::Matrix3d& K = *t.scalar_K;
  ojson sc;
  sc["model"] = "m = K C f_H + o, K lower triangular (rows: sensitivity vectors of the sensor axes)";
  sc["matrix_K"] = to_json_array(K);
  if (t.scalar_sigma) {
    const auto& e = *t.scalar_sigma;
    sc["sigma_K"] = {{e[0], 0.0, 0.0}, {e[1], e[2], 0.0}, {e[3], e[4], e[5]}};
  }
  sc["sensitivity"] = to_json_array(t.sensitivities());
  const Eigen::Vector3d n = t.non_orthogonality_deg();
  sc["non_orthogonality_deg"] = {{"xy", n[0]}, {"xz", n[1]}, {"yz", n[2]}};
  return sc;
}

/// A triad's non-linearity: the Legendre coefficients with rows x, y, z and columns the
/// degrees 2 … 4; the cross-coupling, where it has one, with each axis' partner.
ojson nonlinearity_json(const AxisNonlinearity& nl) {
  auto table = [](const std::array<double, kNonlinearTerms>& c) { return to_json_array(nonlinear_table(c)); };
  ojson j = {{"model",
              "v = m - o; x = v / s; u_i = v_i + s * sum_{n=2..degree} c[i][n-2] * P_n(x_i) (Legendre) + s * e[i] * "
              "x_i * x_partner[i] (cross_coupling; e = 0 without); f_H = C^T K^-1 u"},
             {"degree", nl.shape.degree},
             {"scale", nl.scale},
             {"coefficients", table(nl.coefficients)},
             {"sigma", table(nl.sigma)}};
  if (nl.shape.cross != 0) {
    ojson partner = ojson::array(), e = ojson::array(), sigma = ojson::array();
    for (int i = 0; i < 3; ++i) {
      partner.push_back(kAxisNames[static_cast<std::size_t>(cross_partner(i, nl.shape.cross))]);
      e.push_back(nl.coefficients[static_cast<std::size_t>(cross_index(i))]);
      sigma.push_back(nl.sigma[static_cast<std::size_t>(cross_index(i))]);
    }
    j["cross_coupling"] = {{"partner", partner}, {"coefficients", e}, {"sigma", sigma}};
  }
  return j;
}

/// A triad's thermal polynomials: rows x, y, z, column n − 1 the coefficient of ΔTⁿ.
ojson triad_thermal_json(const TriadThermal& t) {
  ojson cov = ojson::array();
  for (Eigen::Index r = 0; r < t.covariance.rows(); ++r) {
    ojson row = ojson::array();
    for (Eigen::Index c = 0; c < t.covariance.cols(); ++c) row.push_back(t.covariance(r, c));
    cov.push_back(row);
  }
  return {{"model",
           "dT = T - reference_c; w_i = sum_{n=1..offset_degree} offset_per_c[i][n-1] dT^n; k_i = 1 + "
           "sum_{n=1..sensitivity_degree} sensitivity_per_c[i][n-1] dT^n; m_ref_i = o_i + (m_i - o_i - w_i) / k_i"},
          {"offset_degree", t.offset_degree},
          {"sensitivity_degree", t.sensitivity_degree},
          {"offset_per_c", to_json_array(t.offset_coefficients)},
          {"sensitivity_per_c", to_json_array(t.sensitivity_coefficients)},
          {"covariance", cov}};
}

/// The base station's variation removed before the fit (times in UTC as ISO 8601).
ojson field_variation_json(const FieldVariationSummary& f) {
  return {{"source", f.source},
          {"station", f.station},
          {"elements", f.total_only ? "F" : "vector"},
          {"declination_deg", f.declination_deg},
          {"start_utc", format_iso_utc(f.start_utc_s)},
          {"duration_s", f.duration_s},
          {"range_nT", f.range_nT}};
}

/// The thermal calibration's record: T_ref, the range, every term with its σ, the notes.
ojson thermal_json(const ThermalCalibration& t) {
  ojson terms = ojson::array();
  for (const auto& x : t.terms)
    terms.push_back({{"triad", x.triad},
                     {"quantity", x.quantity},
                     {"axis", std::string(1, "xyz"[x.axis])},
                     {"degree", x.degree},
                     {"value", x.value},
                     {"sigma", x.sigma},
                     {"determined", x.determined}});
  return {{"reference_c", t.reference_c}, {"min_c", t.min_c},   {"max_c", t.max_c}, {"source", t.source},
          {"temperatures", t.temperatures}, {"terms", terms}, {"notes", t.notes}};
}

ojson triad_json(const TriadCalibration& t) {
  ojson s;
  s["misalignment_deg"] = angles_json(t.angles_rad);
  s["sigma_deg"] = t.sigma_rad() ? angles_json(*t.sigma_rad()) : ojson(nullptr);
  s["offset"] = to_json_array(t.offset);
  s["unit"] = t.triad.unit();
  s["kind"] = to_string(t.triad.kind);
  s["offset_sigma"] = t.offset_sigma() ? to_json_array(*t.offset_sigma()) : ojson(nullptr);
  s["residual_rms"] = t.residual_rms;
  s["noise_sigma"] = t.noise_sigma;
  if (t.field_W) s["field_W"] = to_json_array(*t.field_W);
  s["covariance"] = t.covariance ? covariance_json(*t.covariance) : ojson(nullptr);
  if (t.scalar_K) s["scalar"] = scalar_json(t);
  if (t.nonlinearity) s["nonlinearity"] = nonlinearity_json(*t.nonlinearity);
  if (t.thermal) s["thermal"] = triad_thermal_json(*t.thermal);
  if (t.static_offset) s["static_offset"] = to_json_array(*t.static_offset);
  s["correction_matrix"] = to_json_array(t.correction_matrix());
  s["C_sensor_housing"] = to_json_array(t.C_sensor_housing());
  return s;
}

ojson steps_json(const Calibration& cal, const Recording& rec) {
  ojson steps = ojson::array();
  for (const auto& f : cal.step_fits) {
    const Step& st = rec.steps.at(f.step);
    steps.push_back({{"rotation", to_string(st.rotation)},
                     {"group", st.group},
                     {"step", st.index},
                     {"line", st.line},
                     {"nominal_deg", optional_json(st.nominal_deg)},
                     {"fitted_deg", optional_json(f.angle_deg)},
                     {"weight", f.weight},
                     {"residual_sigma", f.residual_sigma},
                     {"outlier", f.outlier}});
  }
  return steps;
}

ojson observability_json(const Calibration& cal) {
  ojson obs = ojson::array();
  for (const auto& o : cal.observability) {
    ojson e{{"parameter", o.label}, {"status", to_string(o.status)}};
    if (o.status == ParameterStatus::Determined) {
      if (is_angle(o.parameter.quantity)) e["sigma_deg"] = rad2deg(o.sigma);
      else e["sigma"] = o.sigma;
    } else {
      e["note"] = o.note;
    }
    obs.push_back(e);
  }
  return obs;
}

}  // namespace

std::string calibration_to_json(const Calibration& cal, const Recording* rec) {
  ojson j;
  j["format"] = "hddcal.calibration.v1";
  j["method"] = to_string(cal.method);
  j["model"] = to_string(cal.model);
  j["roll_reference"] = to_string(cal.roll_reference);
  if (rec) j["source"] = rec->source;
  else if (!cal.source.empty()) j["source"] = cal.source;
  auto& sensors = j["sensors"];
  for (const auto& t : cal.triads) sensors[t.triad.name] = triad_json(t);
  // Alignment of each magnetometer to the accelerometer: C_k C_accᵀ (conventions.md).
  if (const auto* acc = cal.accelerometer()) {
    for (const auto& t : cal.triads)
      if (t.triad.kind == TriadKind::Magnetometer)
        sensors[t.triad.name]["C_sensor_acc"] = to_json_array(Eigen::Matrix3d(t.C_sensor_housing() * acc->C_sensor_housing().transpose()));
    if (acc->field_W) j["gravity_mg"] = (*acc->field_W)[2];
  }
  if (cal.tilt_deg) j["turntable_tilt_deg"] = {(*cal.tilt_deg)[0], (*cal.tilt_deg)[1]};
  if (rec && !cal.step_fits.empty()) j["steps"] = steps_json(cal, *rec);
  if (!cal.observability.empty()) j["observability"] = observability_json(cal);
  if (cal.thermal) j["thermal"] = thermal_json(*cal.thermal);
  if (cal.procedure_temperature_c) j["procedure_temperature_c"] = *cal.procedure_temperature_c;
  if (cal.field_variation) j["base_station"] = field_variation_json(*cal.field_variation);
  auto& flags = j["flags"];
  flags = ojson::array();
  for (const auto& f : cal.flags) flags.push_back({{"code", f.name()}, {"message", f.message}});
  j["solver"] = {{"iterations", cal.solver.iterations},
                 {"initial_cost", cal.solver.initial_cost},
                 {"final_cost", cal.solver.final_cost},
                 {"residuals", cal.solver.residuals},
                 {"parameters", cal.solver.parameters},
                 {"converged", cal.solver.converged},
                 {"termination", cal.solver.termination}};
  return j.dump(2) + "\n";
}

namespace {

using detail::JsonFields;

/// A calibration's angles: an object of azimuth, pitch and roll in degrees.
Eigen::Vector3d angles_rad(const JsonFields& in, const nlohmann::json& v, const std::string& path) {
  return {deg2rad(in.number(v, path, "azimuth")), deg2rad(in.number(v, path, "pitch")), deg2rad(in.number(v, path, "roll"))};
}

/// A triad name becomes a C identifier in the export: letters, digits and '_', not starting
/// with a digit, at most 32 characters.
bool is_identifier(const std::string& name) {
  if (name.empty() || name.size() > 32 || std::isdigit(static_cast<unsigned char>(name[0]))) return false;
  return std::all_of(name.begin(), name.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

/// A covariance must be symmetric and positive semi-definite: |C_ij − C_ji| within 1e-9 of
/// √(C_ii C_jj), no eigenvalue below −1e-9 × the largest, every standard deviation of an
/// angle within kMaxSigmaDeg (checked by the caller's σ rule).
void check_covariance(const Eigen::Matrix<double, 6, 6>& cov, const std::string& path, const JsonFields& in) {
  if ((cov.diagonal().array() < 0).any()) throw in.error(path, "a variance must be ≥ 0");
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < r; ++c)
      if (std::abs(cov(r, c) - cov(c, r)) > 1e-9 * std::sqrt(cov(r, r) * cov(c, c)) + 1e-300)
        throw in.error(fmt::format("{}[{}][{}]", path, r, c), "the covariance is not symmetric");
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(cov);
  const double largest = eig.eigenvalues().cwiseAbs().maxCoeff();
  if (!std::isfinite(largest) || eig.eigenvalues().minCoeff() < -1e-9 * largest)
    throw in.error(path, "the covariance is not positive semi-definite");
}

/// Largest 1σ of an angle that is read (deg): beyond half a turn a σ says nothing.
constexpr double kMaxSigmaDeg = 180.0;

std::optional<Eigen::Matrix<double, 6, 6>> covariance_from_json(const nlohmann::json& s, const std::string& path,
                                                                const JsonFields& in) {
  const double d = deg2rad(1.0);
  std::optional<Eigen::Vector3d> sigma;  // rad
  if (s.contains("sigma_deg") && !s["sigma_deg"].is_null()) {
    sigma = angles_rad(in, s["sigma_deg"], path + ".sigma_deg");
    if ((sigma->array() < 0).any()) throw in.error(path + ".sigma_deg", "a standard deviation must be ≥ 0");
    if ((sigma->array() > deg2rad(kMaxSigmaDeg)).any())
      throw in.error(path + ".sigma_deg", fmt::format("a standard deviation beyond {:g}°", kMaxSigmaDeg));
  }
  Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Zero();
  if (s.contains("covariance") && !s["covariance"].is_null()) {
    const std::string cpath = path + ".covariance";
    cov = in.matrix<6>(in.member(s["covariance"], cpath, "matrix"), cpath + ".matrix");
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) cov(r, c) *= (r < 3 ? d : 1.0) * (c < 3 ? d : 1.0);
    check_covariance(cov, cpath + ".matrix", in);
    // Where both are given they must say the same (the writer derives one from the other).
    if (sigma)
      for (int a = 0; a < 3; ++a) {
        const double from_cov = std::sqrt(std::max(cov(a, a), 0.0));
        if (std::abs(from_cov - (*sigma)[a]) > 1e-6 * std::max(from_cov, (*sigma)[a]) + 1e-12)
          throw in.error(path + ".sigma_deg",
                         fmt::format("{}σ {:.6g}° disagrees with the covariance's {:.6g}°", a == 0 ? "azimuth " : a == 1 ? "pitch " : "roll ",
                                     rad2deg((*sigma)[a]), rad2deg(from_cov)));
      }
  } else if (sigma) {
    cov.diagonal().head<3>() = sigma->cwiseAbs2();
  } else {
    return std::nullopt;
  }
  return cov;
}

/// One coefficient and its σ, checked: |c| ≤ kMaxNonlinearCoefficient, 0 where the shape has no
/// such term, σ ≥ 0.
void check_nonlinear_term(double c, double sigma, bool used, const std::string& at, const std::string& sigma_at,
                          const JsonFields& in) {
  if (std::abs(c) > kMaxNonlinearCoefficient)
    throw in.error(at, fmt::format("|c| > {} is not a sensor's non-linearity", kMaxNonlinearCoefficient));
  if (!used && c != 0.0) throw in.error(at, "a coefficient beyond the degree must be 0");
  if (sigma < 0) throw in.error(sigma_at, "a standard deviation must be ≥ 0");
}

/// The cross-coupling partners: one of the two cyclic arrangements (core/nonlinearity.hpp).
int cross_from_json(const nlohmann::json& partner, const std::string& path, const JsonFields& in) {
  if (partner.is_array() && partner.size() == 3)
    for (int k = 1; k <= 2; ++k) {
      bool all = true;
      for (int i = 0; i < 3; ++i)
        all = all && partner[static_cast<std::size_t>(i)] == kAxisNames[static_cast<std::size_t>(cross_partner(i, k))];
      if (all) return k;
    }
  throw in.error(path, "expected the partners [\"y\", \"z\", \"x\"] or [\"z\", \"x\", \"y\"]");
}

AxisNonlinearity nonlinearity_from_json(const nlohmann::json& j, const std::string& path, const JsonFields& in) {
  AxisNonlinearity nl;
  const double degree = in.number(j, path, "degree");
  if (degree != std::floor(degree) || degree < 1 || degree > kMaxNonlinearDegree)
    throw in.error(path + ".degree", fmt::format("the degree must be an integer from 1 to {}", kMaxNonlinearDegree));
  nl.shape.degree = static_cast<int>(degree);
  nl.scale = in.number(j, path, "scale");
  if (!(nl.scale > 0)) throw in.error(path + ".scale", "the scale must be > 0");
  auto table = [&](const char* key, std::array<double, kNonlinearTerms>& out) {
    Eigen::Map<NonlinearTable>(out.data()) = in.matrix<3, kNonlinearTermsPerAxis>(in.member(j, path, key), path + "." + key);
  };
  table("coefficients", nl.coefficients);
  if (j.contains("sigma")) table("sigma", nl.sigma);
  for (int axis = 0; axis < 3; ++axis)
    for (int n = 2; n <= kMaxNonlinearDegree; ++n) {
      const auto i = static_cast<std::size_t>(nonlinear_index(axis, n));
      check_nonlinear_term(nl.coefficients[i], nl.sigma[i], n <= nl.shape.degree,
                           fmt::format("{}.coefficients[{}][{}]", path, axis, n - 2),
                           fmt::format("{}.sigma[{}][{}]", path, axis, n - 2), in);
    }
  if (j.contains("cross_coupling")) {
    const std::string cpath = path + ".cross_coupling";
    const nlohmann::json& cc = j["cross_coupling"];
    nl.shape.cross = cross_from_json(in.member(cc, cpath, "partner"), cpath + ".partner", in);
    const Eigen::Vector3d e = in.vector<3>(in.member(cc, cpath, "coefficients"), cpath + ".coefficients");
    const Eigen::Vector3d sigma =
        cc.contains("sigma") ? Eigen::Vector3d(in.vector<3>(cc["sigma"], cpath + ".sigma")) : Eigen::Vector3d::Zero();
    for (int axis = 0; axis < 3; ++axis) {
      const auto i = static_cast<std::size_t>(cross_index(axis));
      nl.coefficients[i] = e[axis], nl.sigma[i] = sigma[axis];
      check_nonlinear_term(e[axis], sigma[axis], true, fmt::format("{}.coefficients[{}]", cpath, axis),
                           fmt::format("{}.sigma[{}]", cpath, axis), in);
    }
  }
  if (nl.shape.linear())
    throw in.error(path + ".degree", "a non-linearity needs a degree from 2 or a cross_coupling");
  return nl;
}

/// A thermal polynomial's degree: an integer 0 … kMaxThermalDegree.
int thermal_degree(const nlohmann::json& j, const std::string& path, const char* key, const JsonFields& in) {
  const double d = in.number(j, path, key);
  if (d != std::floor(d) || d < 0 || d > kMaxThermalDegree)
    throw in.error(JsonFields::join(path, key), fmt::format("the degree must be an integer from 0 to {}", kMaxThermalDegree));
  return static_cast<int>(d);
}

TriadThermal triad_thermal_from_json(const nlohmann::json& j, const std::string& path, const JsonFields& in) {
  TriadThermal t;
  t.offset_degree = thermal_degree(j, path, "offset_degree", in);
  t.sensitivity_degree = thermal_degree(j, path, "sensitivity_degree", in);
  t.offset_coefficients = in.matrix<3>(in.member(j, path, "offset_per_c"), path + ".offset_per_c");
  t.sensitivity_coefficients = in.matrix<3>(in.member(j, path, "sensitivity_per_c"), path + ".sensitivity_per_c");
  for (int n = 1; n <= kMaxThermalDegree; ++n)
    for (int i = 0; i < 3; ++i) {
      if (n > t.offset_degree && t.offset_coefficients(i, n - 1) != 0.0)
        throw in.error(fmt::format("{}.offset_per_c[{}][{}]", path, i, n - 1), "a coefficient beyond the degree must be 0");
      if (n > t.sensitivity_degree && t.sensitivity_coefficients(i, n - 1) != 0.0)
        throw in.error(fmt::format("{}.sensitivity_per_c[{}][{}]", path, i, n - 1), "a coefficient beyond the degree must be 0");
    }
  const int n = t.parameter_count();
  if (j.contains("covariance") && !(j["covariance"].is_array() && j["covariance"].empty())) {
    const nlohmann::json& c = j["covariance"];
    if (!c.is_array() || c.size() != static_cast<std::size_t>(n))
      throw in.error(path + ".covariance", fmt::format("expected {} rows (the coefficients of the degrees)", n));
    t.covariance.resize(n, n);
    for (int r = 0; r < n; ++r) {
      const auto& row = c[static_cast<std::size_t>(r)];
      if (!row.is_array() || row.size() != static_cast<std::size_t>(n))
        throw in.error(fmt::format("{}.covariance[{}]", path, r), fmt::format("expected {} numbers", n));
      for (int q = 0; q < n; ++q) t.covariance(r, q) = in.number(row[static_cast<std::size_t>(q)], fmt::format("{}.covariance[{}][{}]", path, r, q));
    }
    for (int r = 0; r < n; ++r) {
      if (t.covariance(r, r) < 0) throw in.error(fmt::format("{}.covariance[{}][{}]", path, r, r), "a variance must be ≥ 0");
      for (int q = 0; q < r; ++q)
        if (std::abs(t.covariance(r, q) - t.covariance(q, r)) > 1e-9 * std::sqrt(t.covariance(r, r) * t.covariance(q, q)) + 1e-300)
          throw in.error(fmt::format("{}.covariance[{}][{}]", path, r, q), "the covariance is not symmetric");
    }
  }
  return t;
}

/// The base station's record of a calibration (field_variation_json's keys).
FieldVariationSummary field_variation_from_json(const nlohmann::json& b, const JsonFields& in) {
  FieldVariationSummary f;
  f.source = in.text(in.member(b, "base_station", "source"), "base_station.source");
  if (const nlohmann::json* v = JsonFields::find(b, "station")) f.station = in.text(*v, "base_station.station");
  const std::string elements = in.text(in.member(b, "base_station", "elements"), "base_station.elements");
  if (elements != "F" && elements != "vector") throw in.error("base_station.elements", "expected \"vector\" or \"F\"");
  f.total_only = elements == "F";
  f.declination_deg = in.number_in(in.member(b, "base_station", "declination_deg"), "base_station.declination_deg", -180, 180, "°");
  try {
    f.start_utc_s = parse_iso_utc(in.text(in.member(b, "base_station", "start_utc"), "base_station.start_utc"));
  } catch (const ArgumentError& e) {
    throw in.error("base_station.start_utc", e.what());
  }
  f.duration_s = in.number_in(in.member(b, "base_station", "duration_s"), "base_station.duration_s", 0, 1e7, "s");
  f.range_nT = in.number_in(in.member(b, "base_station", "range_nT"), "base_station.range_nT", 0, 1e5, "nT");
  return f;
}

/// The thermal record: T_ref and the range are required, the terms and notes kept where given.
ThermalCalibration thermal_from_json(const nlohmann::json& j, const JsonFields& in) {
  ThermalCalibration t;
  t.reference_c = in.number(j, "thermal", "reference_c");
  t.min_c = in.number(j, "thermal", "min_c");
  t.max_c = in.number(j, "thermal", "max_c");
  for (double v : {t.reference_c, t.min_c, t.max_c})
    if (!(v >= kMinPlausibleTemperatureC && v <= kMaxPlausibleTemperatureC))
      throw in.error("thermal", fmt::format("a temperature must lie within {:g} … {:g} °C", kMinPlausibleTemperatureC,
                                            kMaxPlausibleTemperatureC));
  if (t.min_c > t.max_c) throw in.error("thermal.min_c", "min_c must not exceed max_c");
  if (j.contains("source") && j["source"].is_string()) t.source = j["source"].get<std::string>();
  if (j.contains("temperatures") && j["temperatures"].is_number_unsigned()) t.temperatures = j["temperatures"].get<int>();
  if (j.contains("notes") && j["notes"].is_array())
    for (const auto& n : j["notes"])
      if (n.is_string()) t.notes.push_back(n.get<std::string>());
  if (j.contains("terms") && j["terms"].is_array())
    for (const auto& x : j["terms"]) {
      if (!x.is_object()) continue;
      ThermalTerm term;
      auto text = [&](const char* k) { return x.contains(k) && x[k].is_string() ? x[k].get<std::string>() : std::string(); };
      auto number = [&](const char* k) { return x.contains(k) && x[k].is_number() ? x[k].get<double>() : 0.0; };
      term.triad = text("triad");
      term.quantity = text("quantity");
      term.axis = text("axis") == "y" ? 1 : text("axis") == "z" ? 2 : 0;
      term.degree = static_cast<int>(number("degree"));
      term.value = number("value");
      term.sigma = number("sigma");
      term.determined = !(x.contains("determined") && x["determined"].is_boolean()) || x["determined"].get<bool>();
      t.terms.push_back(term);
    }
  return t;
}

TriadCalibration triad_from_json(const std::string& name, const nlohmann::json& s, const JsonFields& in) {
  const std::string path = "sensors." + csv::excerpt(name);
  if (!is_identifier(name))
    throw in.error(path, "a triad name must be an identifier (letters, digits, '_'; at most 32 characters)");
  TriadCalibration t;
  t.triad.name = name;
  const std::string unit = in.text(in.member(s, path, "unit"), path + ".unit");
  if (unit != "mg" && unit != "nT") throw in.error(path + ".unit", fmt::format("unit '{}' is not mg or nT", csv::excerpt(unit)));
  t.triad.kind = unit == "mg" ? TriadKind::Accelerometer : TriadKind::Magnetometer;
  t.angles_rad = angles_rad(in, in.member(s, path, "misalignment_deg"), path + ".misalignment_deg");
  if ((t.angles_rad.array().abs() > kPi).any())
    throw in.error(path + ".misalignment_deg", "an angle must lie within ±180°");
  t.offset = in.vector<3>(in.member(s, path, "offset"), path + ".offset");
  t.covariance = covariance_from_json(s, path, in);
  if (s.contains("residual_rms")) t.residual_rms = in.number(s, path, "residual_rms");
  if (s.contains("noise_sigma")) t.noise_sigma = in.number(s, path, "noise_sigma");
  if (t.residual_rms < 0 || t.noise_sigma < 0) throw in.error(path, "residual_rms and noise_sigma must be ≥ 0");
  if (s.contains("scalar") && s["scalar"].contains("matrix_K")) {
    const Eigen::Matrix3d K = in.matrix<3>(s["scalar"]["matrix_K"], path + ".scalar.matrix_K");
    if (!(K.determinant() > 0)) throw in.error(path + ".scalar.matrix_K", "not an invertible scalar matrix");
    t.scalar_K = K;
  }
  if (s.contains("field_W")) t.field_W = in.vector<3>(s["field_W"], path + ".field_W");
  if (s.contains("nonlinearity")) t.nonlinearity = nonlinearity_from_json(s["nonlinearity"], path + ".nonlinearity", in);
  if (s.contains("thermal")) t.thermal = triad_thermal_from_json(s["thermal"], path + ".thermal", in);
  if (s.contains("static_offset")) t.static_offset = in.vector<3>(s["static_offset"], path + ".static_offset");
  return t;
}

StepFit step_from_json(const nlohmann::json& st, std::size_t i, const JsonFields& in) {
  const std::string path = fmt::format("steps[{}]", i);
  StepFit f;
  f.step = i;
  if (st.contains("fitted_deg") && !st["fitted_deg"].is_null()) f.angle_deg = in.number(st, path, "fitted_deg");
  if (st.contains("weight")) f.weight = in.number(st, path, "weight");
  if (st.contains("residual_sigma")) f.residual_sigma = in.number(st, path, "residual_sigma");
  if (st.contains("outlier")) f.outlier = st["outlier"].is_boolean() && st["outlier"].get<bool>();
  return f;
}

template <typename E>
E enum_from_json(const nlohmann::json& j, const char* key, E fallback, std::optional<E> (*parse)(std::string_view),
                 const JsonFields& in) {
  if (!j.contains(key)) return fallback;
  const std::string text = in.text(j[key], key);
  if (const auto e = parse(text)) return *e;
  throw in.error(key, fmt::format("'{}' is not a known value", csv::excerpt(text)));
}

/// The solver's summary (each field optional, as a calibration by another tool may not record
/// it; a field that is there must be of its type: a count a non-negative integer).
SolverSummary solver_from_json(const nlohmann::json& sv, const JsonFields& in) {
  if (!sv.is_object()) throw in.error("solver", "expected an object");
  SolverSummary out;
  const auto count = [&](const char* key) -> std::size_t {
    const nlohmann::json* v = JsonFields::find(sv, key);
    if (!v) return 0;
    if (!v->is_number_unsigned() || v->get<std::uintmax_t>() > std::uintmax_t{1} << 40)
      throw in.error(JsonFields::join("solver", key), "expected a count (an integer ≥ 0)");
    return v->get<std::size_t>();
  };
  out.iterations = static_cast<int>(std::min<std::size_t>(count("iterations"), 1u << 30));
  out.residuals = count("residuals");
  out.parameters = count("parameters");
  if (JsonFields::find(sv, "initial_cost")) out.initial_cost = in.number(sv, "solver", "initial_cost");
  if (JsonFields::find(sv, "final_cost")) out.final_cost = in.number(sv, "solver", "final_cost");
  if (const nlohmann::json* c = JsonFields::find(sv, "converged")) {
    if (!c->is_boolean()) throw in.error("solver.converged", "expected true or false");
    out.converged = c->get<bool>();
  }
  if (const nlohmann::json* t = JsonFields::find(sv, "termination")) out.termination = in.text(*t, "solver.termination");
  return out;
}

}  // namespace

Calibration calibration_from_json(std::string_view text, const std::string& source) {
  const nlohmann::json j = detail::parse_json(text, source);
  const JsonFields in(source);
  if (!j.is_object() || !j.contains("format") || j["format"] != "hddcal.calibration.v1")
    throw in.error("", "not an hddcal calibration (expected \"format\": \"hddcal.calibration.v1\")");
  if (!j.contains("sensors") || !j["sensors"].is_object() || j["sensors"].empty())
    throw in.error("sensors", "expected an object with one entry per triad");
  Calibration cal;
  cal.method = enum_from_json(j, "method", Method::Ml, &method_from_string, in);
  cal.model = enum_from_json(j, "model", Model::Rotations, &model_from_string, in);
  cal.roll_reference = enum_from_json(j, "roll_reference", RollReference::Housing, &roll_reference_from_string, in);
  for (const auto& [name, s] : j["sensors"].items()) {
    for (const auto& other : cal.triads)
      if (csv::lower(other.triad.name) == csv::lower(name))
        throw in.error("sensors." + csv::excerpt(name), fmt::format("clashes with the triad '{}' (names differ only in case)", other.triad.name));
    cal.triads.push_back(triad_from_json(name, s, in));
  }
  if (std::count_if(cal.triads.begin(), cal.triads.end(),
                    [](const TriadCalibration& t) { return t.triad.kind == TriadKind::Accelerometer; }) > 1)
    throw in.error("sensors", "more than one triad in mg (one accelerometer per unit)");
  // Optional diagnostics: the fitted step angles (one per step of the recording), the tilt, the flags.
  if (j.contains("steps")) {
    if (!j["steps"].is_array()) throw in.error("steps", "expected an array");
    for (std::size_t i = 0; i < j["steps"].size(); ++i) cal.step_fits.push_back(step_from_json(j["steps"][i], i, in));
  }
  if (j.contains("turntable_tilt_deg")) cal.tilt_deg = in.vector<2>(j["turntable_tilt_deg"], "turntable_tilt_deg");
  if (j.contains("flags") && j["flags"].is_array())
    for (const auto& f : j["flags"])
      if (f.is_object() && f.contains("code") && f["code"].is_string()) {
        // A code this version does not know is kept as written (FlagCode::Other).
        const std::string code = f["code"].get<std::string>();
        const std::optional<FlagCode> known = flag_code_from_string(code);
        const bool other = !known || *known == FlagCode::Other;
        cal.flags.push_back({other ? FlagCode::Other : *known,
                             f.contains("message") && f["message"].is_string() ? f["message"].get<std::string>() : "",
                             other ? code : std::string()});
      }
  if (j.contains("source") && j["source"].is_string()) cal.source = j["source"].get<std::string>();
  if (const nlohmann::json* sv = JsonFields::find(j, "solver")) cal.solver = solver_from_json(*sv, in);
  if (j.contains("thermal")) cal.thermal = thermal_from_json(j["thermal"], in);
  if (j.contains("procedure_temperature_c")) {
    const double t = in.number(j, "", "procedure_temperature_c");
    if (!(t >= kMinPlausibleTemperatureC && t <= kMaxPlausibleTemperatureC))
      throw in.error("procedure_temperature_c", fmt::format("a temperature must lie within {:g} … {:g} °C",
                                                            kMinPlausibleTemperatureC, kMaxPlausibleTemperatureC));
    cal.procedure_temperature_c = t;
  }
  if (const nlohmann::json* b = JsonFields::find(j, "base_station")) cal.field_variation = field_variation_from_json(*b, in);
  for (const auto& t : cal.triads)
    if (t.thermal && !cal.thermal)
      throw in.error("sensors." + t.triad.name + ".thermal", "thermal terms need the top-level \"thermal\" (T_ref, range)");
  // The accelerometer first, as in a Recording.
  std::stable_partition(cal.triads.begin(), cal.triads.end(),
                        [](const TriadCalibration& t) { return t.triad.kind == TriadKind::Accelerometer; });
  return cal;
}

Calibration read_calibration(const std::filesystem::path& path) {
  return calibration_from_json(csv::read_text(path, csv::kMaxCalibrationBytes), path.string());
}

}  // namespace hddcal
