#include "hddcal/navigation/borepath/tool_model.hpp"

#include <fmt/format.h>

#include <cmath>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"

namespace hddcal {

namespace {

/// Standard gravity (m/s² per g): the accelerometer's mg in SI.
constexpr double kMilliG = 9.80665e-3;

double rms2(double a, double b) { return std::sqrt(0.5 * (a * a + b * b)); }

/// The σ of one triad's quantities in the tool's axes (z = housing x).
struct SensorSigma {
  double bias_z = 0, bias_xy = 0;    // the triad's unit
  double scale_z = 0, scale_xy = 0;  // relative; 0 when K was not estimated
  bool has_scale = false;
  double tilt = 0;                   // rad
};

SensorSigma sigma_of(const TriadCalibration& t) {
  if (!t.covariance) throw ArgumentError(fmt::format("the calibration of {} has no covariance", t.triad.name));
  const Eigen::Vector3d o = *t.offset_sigma(), a = *t.sigma_rad();
  SensorSigma s;
  s.bias_z = o.x();
  s.bias_xy = rms2(o.y(), o.z());
  s.tilt = rms2(a[0], a[1]);  // γ (about z) and δ (about y) tilt the housing-x axis
  if (t.scalar_sigma) {
    const auto& k = *t.scalar_sigma;  // K = [k0 0 0; k1 k2 0; k3 k4 k5]: k0, k2, k5 are the axes' scale
    s.has_scale = true;
    s.scale_z = k[0];
    s.scale_xy = rms2(k[2], k[5]);
  }
  return s;
}

/// The σ of the mean of the magnetometers (independent calibrations).
SensorSigma mean_of(const std::vector<SensorSigma>& v) {
  SensorSigma m;
  m.has_scale = true;
  const double n = static_cast<double>(v.size());
  for (const auto& s : v) {
    m.bias_z += s.bias_z * s.bias_z, m.bias_xy += s.bias_xy * s.bias_xy;
    m.scale_z += s.scale_z * s.scale_z, m.scale_xy += s.scale_xy * s.scale_xy;
    m.tilt += s.tilt * s.tilt;
    m.has_scale = m.has_scale && s.has_scale;
  }
  m.bias_z = std::sqrt(m.bias_z) / n, m.bias_xy = std::sqrt(m.bias_xy) / n;
  m.scale_z = std::sqrt(m.scale_z) / n, m.scale_xy = std::sqrt(m.scale_xy) / n;
  m.tilt = std::sqrt(m.tilt) / n;
  return m;
}

}  // namespace

namespace {

/// The random twin of a bias term (code + "-R"): the readings' noise at a station, the
/// accelerometer's (m/s²) or the mean magnetometer's (nT); none for other terms.
std::optional<ErrorTerm> noise_twin(const ErrorTerm& term, double acc_noise_si, double mag_noise_nT) {
  const bool acc_bias = term.code == "ABZ" || term.code == "ABXY-TI1S" || term.code == "ABXY-TI2S";
  const bool mag_bias = term.code == "MBZ" || term.code == "MBXY-TI1S" || term.code == "MBXY-TI2S";
  if (!acc_bias && !mag_bias) return std::nullopt;
  ErrorTerm n = term;
  n.code += "-R";
  n.propagation = Propagation::Random;
  n.magnitude = acc_bias ? acc_noise_si : mag_noise_nT;
  n.magnitude_as_given = n.magnitude / *error_model_unit_to_si(term.unit);
  n.description = "Reading noise at a station (hddcal: the calibration's noise σ per reading)";
  n.erratum.clear();
  return n;
}

/// A term the unit's own model sets: its code, whether it applies, its magnitude (SI) and whence.
struct Rule {
  const char* code;
  bool applies;
  double si;
  const char* from;  ///< a literal (a std::string here drew gcc 12's false -Warray-bounds)
};

/// The declination's terms where the reference gives its σ: DEC-U takes it, the other global
/// declination terms (which it holds) 0.
std::vector<Rule> declination_rules(const ToolModelOptions& options) {
  const bool given = options.declination_sigma_rad.has_value();
  std::vector<Rule> out{{"DEC-U", given, options.declination_sigma_rad.value_or(0.0), "the reference's declination σ"}};
  for (const char* code : {"DEC-OS", "DEC-OH", "DEC-OI", "DBH-U", "DBH-OS", "DBH-OH", "DBH-OI"})
    out.push_back({code, given, 0.0, "in the reference's declination σ"});
  const bool base = options.random_declination_sigma_rad.has_value();
  out.push_back({"DECR", base, options.random_declination_sigma_rad.value_or(0.0), "what the base station leaves"});
  out.push_back({"DBHR", base, 0.0, "in DECR (the base station's)"});
  return out;
}

}  // namespace

void ToolModelOptions::validate() const {
  if (axial_interference_nT && !(*axial_interference_nT >= 0 && *axial_interference_nT <= 1e5))
    throw ArgumentError("tool model: the axial interference σ must lie in 0 … 100 000 nT");
  if (declination_sigma_rad && !(*declination_sigma_rad >= 0 && *declination_sigma_rad <= kPi / 2))
    throw ArgumentError("tool model: the declination σ must lie in 0 … 90°");
  if (random_declination_sigma_rad && !(*random_declination_sigma_rad >= 0 && *random_declination_sigma_rad <= kPi / 2))
    throw ArgumentError("tool model: the random declination σ must lie in 0 … 90°");
  if (depth_reference_sigma_m && !(*depth_reference_sigma_m >= 0 && *depth_reference_sigma_m <= 10))
    throw ArgumentError("tool model: the depth reference's σ must lie in 0 … 10 m");
  if (tool_tilt_sigma_rad && !(*tool_tilt_sigma_rad >= 0 && *tool_tilt_sigma_rad <= 5 * kPi / 180))
    throw ArgumentError("tool model: the tool's tilt σ in the hole must lie in 0 … 5°");
}

namespace {
/// The housing's random tilt in the hole (ToolModelOptions::tool_tilt_sigma_rad): two Align
/// terms, R, high side (inclination weight 1) and lateral (azimuth weight 1/sin I).
std::vector<ErrorTerm> tool_tilt_terms(double sigma_rad) {
  std::vector<ErrorTerm> out;
  for (const bool high : {true, false}) {
    ErrorTerm t;
    t.code = t.weighting = high ? "XYMR-H" : "XYMR-L";
    t.description = std::string("HDD: the housing's tilt in the hole from station to station, ") + (high ? "high side" : "lateral");
    t.reference = "hddcal";
    t.type = "Align";
    t.unit = "deg";
    t.magnitude = sigma_rad;
    t.magnitude_as_given = sigma_rad * 180.0 / kPi;
    t.propagation = Propagation::Random;
    t.depth = "0";
    t.inclination = high ? "1" : "0";
    t.azimuth = high ? "0" : "1 / Sin(Inc)";
    out.push_back(std::move(t));
  }
  return out;
}

/// Beside each XYM term of `tm`'s model a term of the same weighting and propagation at the
/// calibration's tilt σ (rad), code + "-CAL", Type Sensor; each said in tm.replaced.
std::vector<ErrorTerm> calibration_tilt_terms(ToolModel& tm, double tilt) {
  std::vector<ErrorTerm> own_tilt;
  for (const auto& term : tm.model.terms) {
    if (!term.code.starts_with("XYM") || term.code.ends_with("-CAL")) continue;
    ErrorTerm t = term;
    t.code = t.weighting = term.code + "-CAL";
    t.type = "Sensor";
    t.unit = "deg";
    t.magnitude = tilt;
    t.magnitude_as_given = tilt * 180.0 / kPi;
    t.description = term.description + ": the calibration's sensor-to-housing tilt (hddcal: acc and mean mag axis tilt RMS σ)";
    t.erratum.clear();
    tm.replaced.push_back({t.code, 0.0, t.magnitude_as_given, t.unit, "acc and mean mag axis tilt RMS σ (added)"});
    own_tilt.push_back(std::move(t));
  }
  return own_tilt;
}

}  // namespace

ToolModel tool_error_model(const Calibration& cal, const ErrorModel& base, const ToolModelOptions& options) {
  options.validate();
  const TriadCalibration* acc = cal.accelerometer();
  std::vector<SensorSigma> mags;
  double mag_noise = 0;
  for (const auto& t : cal.triads)
    if (t.triad.kind == TriadKind::Magnetometer) {
      mags.push_back(sigma_of(t));
      mag_noise += t.noise_sigma * t.noise_sigma;
    }
  if (!acc || mags.empty()) throw ArgumentError("a tool model needs the calibration of an accelerometer and a magnetometer");
  const SensorSigma a = sigma_of(*acc), m = mean_of(mags);
  mag_noise = std::sqrt(mag_noise) / static_cast<double>(mags.size());
  const double tilt = rms2(a.tilt, m.tilt);
  std::vector<Rule> rules = declination_rules(options);
  rules.insert(rules.end(), {
      {"ABZ", true, a.bias_z * kMilliG, "acc offset x σ"},
      {"ABXY-TI1S", true, a.bias_xy * kMilliG, "acc offset y,z RMS σ"},
      {"ABXY-TI2S", true, a.bias_xy * kMilliG, "acc offset y,z RMS σ"},
      {"MBZ", true, m.bias_z, "mean mag offset x σ"},
      {"MBXY-TI1S", true, m.bias_xy, "mean mag offset y,z RMS σ"},
      {"MBXY-TI2S", true, m.bias_xy, "mean mag offset y,z RMS σ"},
      {"ASZ", a.has_scale, a.scale_z, "acc sensitivity x σ"},
      {"ASXY-TI1S", a.has_scale, a.scale_xy, "acc sensitivity y,z RMS σ"},
      {"ASXY-TI2S", a.has_scale, a.scale_xy, "acc sensitivity y,z RMS σ"},
      {"ASXY-TI3S", a.has_scale, a.scale_xy, "acc sensitivity y,z RMS σ"},
      {"MSZ", m.has_scale, m.scale_z, "mean mag sensitivity x σ"},
      {"MSXY-TI1S", m.has_scale, m.scale_xy, "mean mag sensitivity y,z RMS σ"},
      {"MSXY-TI2S", m.has_scale, m.scale_xy, "mean mag sensitivity y,z RMS σ"},
      {"MSXY-TI3S", m.has_scale, m.scale_xy, "mean mag sensitivity y,z RMS σ"},
      {"AMIL", options.axial_interference_nT.has_value(), options.axial_interference_nT.value_or(0.0),
       "the run's interference estimate: σ of the mean mag's axial field"},
      {"DRFR", options.depth_reference_sigma_m.has_value(), options.depth_reference_sigma_m.value_or(0.0),
       "an HDD rig's md per station (a count of rods)"},
  });
  ToolModel out;
  out.model = base;
  out.model.info.name = (base.info.name.empty() ? std::string("base model") : base.info.name) + ", sensor terms from hddcal";
  std::vector<ErrorTerm> noise;
  for (auto& term : out.model.terms) {
    for (const auto& r : rules) {
      if (term.code != r.code || !r.applies) continue;
      const double factor = *error_model_unit_to_si(term.unit);
      out.replaced.push_back({term.code, term.magnitude_as_given, r.si / factor, term.unit, r.from});
      term.magnitude = r.si;
      term.magnitude_as_given = r.si / factor;
      term.description += std::string(" (hddcal: ") + r.from + ")";
    }
    if (options.noise_terms)
      if (auto n = noise_twin(term, acc->noise_sigma * kMilliG, mag_noise)) noise.push_back(std::move(*n));
  }
  for (auto& n : noise) out.model.terms.push_back(std::move(n));
  // The XYM terms stay the base's: the tool's axis against the borehole's (sag,
  // centralisation, the housing in the hole), which a calibration against the housing does not
  // measure. The calibration's own residual tilt of the sensors to the housing is a term of
  // its own beside each (code + "-CAL"): a sensor term, which turns the measured attitude.
  std::vector<ErrorTerm> own_tilt = calibration_tilt_terms(out, tilt);
  for (auto& t : own_tilt) out.model.terms.push_back(std::move(t));
  if (options.tool_tilt_sigma_rad)
    for (auto& t : tool_tilt_terms(*options.tool_tilt_sigma_rad)) {
      out.replaced.push_back({t.code, 0.0, t.magnitude_as_given, t.unit, "the housing's tilt in the hole (added)"});
      out.model.terms.push_back(std::move(t));
    }
  return out;
}

}  // namespace hddcal
