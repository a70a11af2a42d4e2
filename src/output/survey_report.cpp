#include "hddcal/output/survey_report.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "hddcal/core/rotation.hpp"
#include "hddcal/io/csv_field.hpp"

namespace hddcal {
namespace {

std::string optional_value(const std::optional<double>& v) { return v ? fmt::format("{:.4f}", *v) : std::string(); }

/// The `thermal` column is written where the calibration has thermal terms.
bool thermal_column(const SurveyRun& run) {
  return !run.stations.empty() && run.stations.front().thermal != ThermalStatus::None;
}

std::string header(const SensorLog& log, const SurveyRun& run) {
  std::string out;
  for (const auto& n : log.id_names) out += n + ",";
  using namespace survey_column;
  out += fmt::format("{},{},{},{},{},{},{}", kAzimuth, kPitch, kRoll, kInclination, kGravity, kField, kDip);
  for (const auto& t : log.triads)
    if (t.kind == TriadKind::Magnetometer) out += fmt::format(",azimuth_{}_deg", t.name);
  out += fmt::format(",{},{},{},{},{},{},{}", kGravityError, kFieldError, kDipError, kPass, kSigmaAzimuth,
                     kSigmaInclination, kSigmaToolface);
  if (!run.interference.empty()) out += fmt::format(",{},btotal_uncorrected_nT,dip_uncorrected_deg", kAzimuthUncorrected);
  if (!run.stations.empty() && run.stations.front().azimuth_true) out += fmt::format(",{}", kAzimuthTrue);
  if (!run.stations.empty() && run.stations.front().sigma_azimuth_true) out += ",sigma_azimuth_true_deg";
  out += ",failed_checks";
  return out + (thermal_column(run) ? fmt::format(",{}\n", kThermal) : "\n");
}

}  // namespace

std::string survey_to_csv(const SensorLog& log, const SurveyRun& run) {
  std::string out = header(log, run);
  const bool true_sigma = !run.stations.empty() && run.stations.front().sigma_azimuth_true;
  const bool true_azimuth = !run.stations.empty() && run.stations.front().azimuth_true;
  for (std::size_t i = 0; i < run.stations.size(); ++i) {
    const SurveyStation& s = run.stations[i].station;
    for (const auto& id : log.rows[i].ids) out += id + ",";
    out += fmt::format("{:.4f},{:.4f},{:.4f},{:.4f},{:.3f},{:.1f},{:.4f}", rad2deg(s.orientation.azimuth),
                       rad2deg(s.orientation.pitch), rad2deg(s.orientation.roll), rad2deg(s.orientation.inclination()),
                       s.gravity_mg, s.field_nT, rad2deg(s.dip));
    for (double az : s.azimuth_per_mag) out += fmt::format(",{:.4f}", rad2deg(az));
    out += fmt::format(",{},{},{},{}", optional_value(s.gravity_error_mg), optional_value(s.field_error_nT),
                       optional_value(s.dip_error_deg), s.pass ? "pass" : "fail");
    if (const auto& sg = run.stations[i].sigma)
      out += fmt::format(",{:.5f},{:.5f},{:.5f}", rad2deg(sg->azimuth), rad2deg(sg->inclination), rad2deg(sg->toolface));
    else
      out += ",,,";
    if (const auto& u = run.stations[i].uncorrected)
      out += fmt::format(",{:.4f},{:.1f},{:.4f}", rad2deg(u->orientation.azimuth), u->field_nT, rad2deg(u->dip));
    if (true_azimuth) out += fmt::format(",{:.4f}", rad2deg(run.stations[i].azimuth_true.value_or(0.0)));
    if (true_sigma) {
      const auto& t = run.stations[i].sigma_azimuth_true;
      out += t ? fmt::format(",{:.5f}", rad2deg(*t)) : std::string(",");
    }
    out += ',';
    out += csv_field(failed_checks(s, run.options));
    if (thermal_column(run)) out += fmt::format(",{}", to_string(run.stations[i].thermal));
    out += '\n';
  }
  return out;
}

std::string interference_to_json(const InterferenceEstimate& e) {
  nlohmann::ordered_json j;
  j["format"] = "hddcal.interference.v1";
  j["mode"] = to_string(e.mode);
  nlohmann::ordered_json terms = nlohmann::ordered_json::array();
  for (const auto& t : e.terms) {
    nlohmann::ordered_json x = {{"name", t.name},   {"kind", to_string(t.kind)}, {"unit", t.unit}, {"value", t.value},
                                {"sigma", t.sigma}, {"sigma_calibration", t.sigma_calibration}, {"prior_sigma", t.prior_sigma},
                                {"determined", t.determined}};
    if (!t.triad.empty()) x["triad"] = t.triad;
    if (!t.reasons.empty()) {
      nlohmann::ordered_json codes = nlohmann::ordered_json::array();
      for (UndeterminedReason r : t.reasons) codes.push_back(to_string(r));
      x["reasons"] = codes;
    }
    if (!t.why.empty()) x["why"] = t.why;
    terms.push_back(x);
  }
  j["terms"] = terms;
  nlohmann::ordered_json names = nlohmann::ordered_json::array(), values = names, cov = names;
  for (Eigen::Index a = 0; a < e.theta.size(); ++a) {
    names.push_back(e.terms[static_cast<std::size_t>(a)].name);
    values.push_back(e.theta[a]);
    nlohmann::ordered_json row = nlohmann::ordered_json::array();
    for (Eigen::Index b = 0; b < e.theta.size(); ++b) row.push_back(e.covariance(a, b));
    cov.push_back(row);
  }
  j["theta"] = {{"names", names}, {"values", values}, {"covariance", cov}};
  nlohmann::ordered_json field = nlohmann::ordered_json::object(), map = field;
  for (std::size_t k = 0; k < e.field_map.size(); ++k) {
    if (e.field_map[k].isZero()) continue;
    const Eigen::Vector3d d = e.field_at(k);
    field[e.triads[k]] = {d[0], d[1], d[2]};
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    for (Eigen::Index r = 0; r < 3; ++r) {
      nlohmann::ordered_json row = nlohmann::ordered_json::array();
      for (Eigen::Index c = 0; c < e.field_map[k].cols(); ++c) row.push_back(e.field_map[k](r, c));
      rows.push_back(row);
    }
    map[e.triads[k]] = rows;
  }
  j["field_H_nT"] = field;
  j["field_map"] = map;
  j["local_field"] = {{"Btotal (nT)", e.field_nT}, {"Dip (deg)", rad2deg(e.dip_rad)}, {"gravity (mg)", e.gravity_mg}};
  j["noise"] = {{"acc_mg", e.acc_sigma_mg}, {"mag_nT", e.mag_sigma_nT}};
  nlohmann::ordered_json rejected = nlohmann::ordered_json::array(), outliers = rejected;
  for (const auto& s : e.stations) {
    if (s.rejected) rejected.push_back(s.label);
    if (s.outlier)
      outliers.push_back({{"station", s.label}, {"residual_sigma", s.residual_sigma}, {"weight", s.weight},
                          {"rejected", s.rejected}});
  }
  j["stations"] = e.stations.size();
  j["stations_rejected"] = rejected;
  j["outliers"] = outliers;
  j["notes"] = e.notes;
  return j.dump(1) + "\n";
}

}  // namespace hddcal
