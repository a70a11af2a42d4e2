// Calibration JSON (formats.md, "Calibration result") and atomic file output.
#include <fmt/format.h>

#include <Eigen/LU>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "io/csv.hpp"
#include "hddcal/core/errors.hpp"
#include "io/json_input.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/core/rotation.hpp"

namespace hddcal {

namespace {

nlohmann::ordered_json vec(const Eigen::Vector3d& v) { return {v[0], v[1], v[2]}; }

nlohmann::ordered_json angles_json(const Eigen::Vector3d& rad) {
  return {{"azimuth", rad2deg(rad[0])}, {"pitch", rad2deg(rad[1])}, {"roll", rad2deg(rad[2])}};
}

}  // namespace

std::string calibration_to_json(const Calibration& cal, const Recording* rec) {
  nlohmann::ordered_json j;
  j["format"] = "hddcal.calibration.v1";
  j["method"] = cal.method;
  j["model"] = cal.model;
  j["roll_reference"] = cal.roll_reference;
  if (rec) j["source"] = rec->source;
  auto& sensors = j["sensors"];
  for (const auto& t : cal.triads) {
    nlohmann::ordered_json s;
    s["misalignment_deg"] = angles_json(t.angles_rad);
    s["sigma_deg"] = angles_json(t.sigma_rad());
    s["offset"] = vec(t.offset);
    s["unit"] = t.triad.unit();
    s["kind"] = to_string(t.triad.kind);
    s["offset_sigma"] = vec(t.covariance.diagonal().tail<3>().cwiseMax(0.0).cwiseSqrt());
    s["residual_rms"] = t.residual_rms;
    s["noise_sigma"] = t.noise_sigma;
    if (t.field_W) s["field_W"] = vec(*t.field_W);
    // Covariance of [γ, δ, ε (deg), o_x, o_y, o_z (unit)].
    Eigen::Matrix<double, 6, 6> cov = t.covariance;
    const double d = rad2deg(1.0);
    cov.topLeftCorner<3, 3>() *= d * d;
    cov.topRightCorner<3, 3>() *= d;
    cov.bottomLeftCorner<3, 3>() *= d;
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    for (int r = 0; r < 6; ++r) {
      nlohmann::ordered_json row = nlohmann::ordered_json::array();
      for (int c = 0; c < 6; ++c) row.push_back(cov(r, c));
      rows.push_back(row);
    }
    s["covariance"] = {{"order", {"azimuth_deg", "pitch_deg", "roll_deg", "offset_x", "offset_y", "offset_z"}},
                       {"matrix", rows}};
    if (t.scalar_K) {
      const Eigen::Matrix3d& K = *t.scalar_K;
      nlohmann::ordered_json sc;
      sc["model"] = "m = K C f_H + o, K lower triangular (rows: sensitivity vectors of the sensor axes)";
      sc["matrix_K"] = {{K(0, 0), K(0, 1), K(0, 2)}, {K(1, 0), K(1, 1), K(1, 2)}, {K(2, 0), K(2, 1), K(2, 2)}};
      if (t.scalar_sigma) {
        const auto& e = *t.scalar_sigma;
        sc["sigma_K"] = {{e[0], 0.0, 0.0}, {e[1], e[2], 0.0}, {e[3], e[4], e[5]}};
      }
      sc["sensitivity"] = vec(t.sensitivities());
      sc["non_orthogonality_deg"] = {{"xy", t.non_orthogonality_deg()[0]}, {"xz", t.non_orthogonality_deg()[1]},
                                     {"yz", t.non_orthogonality_deg()[2]}};
      s["scalar"] = sc;
    }
    const Eigen::Matrix3d M = t.correction_matrix();
    s["correction_matrix"] = {{M(0, 0), M(0, 1), M(0, 2)}, {M(1, 0), M(1, 1), M(1, 2)}, {M(2, 0), M(2, 1), M(2, 2)}};
    const Eigen::Matrix3d C = t.C_sensor_housing();
    s["C_sensor_housing"] = {{C(0, 0), C(0, 1), C(0, 2)}, {C(1, 0), C(1, 1), C(1, 2)}, {C(2, 0), C(2, 1), C(2, 2)}};
    sensors[t.triad.name] = s;
  }
  // Alignment of each magnetometer to the accelerometer: C_k C_accᵀ (conventions.md).
  if (const auto* acc = cal.find("acc")) {
    for (const auto& t : cal.triads) {
      if (t.triad.kind != TriadKind::Magnetometer) continue;
      const Eigen::Matrix3d R = t.C_sensor_housing() * acc->C_sensor_housing().transpose();
      sensors[t.triad.name]["C_sensor_acc"] = {
          {R(0, 0), R(0, 1), R(0, 2)}, {R(1, 0), R(1, 1), R(1, 2)}, {R(2, 0), R(2, 1), R(2, 2)}};
    }
    if (acc->field_W) j["gravity_mg"] = (*acc->field_W)[2];
  }
  if (cal.tilt_deg) j["turntable_tilt_deg"] = {(*cal.tilt_deg)[0], (*cal.tilt_deg)[1]};
  if (rec && !cal.step_fits.empty()) {
    auto& steps = j["steps"];
    steps = nlohmann::ordered_json::array();
    for (const auto& f : cal.step_fits) {
      const Step& st = rec->steps.at(f.step);
      steps.push_back({{"rotation", to_string(st.rotation)},
                       {"group", st.group},
                       {"step", st.index},
                       {"line", st.line},
                       {"nominal_deg", st.nominal_deg ? nlohmann::ordered_json(*st.nominal_deg) : nlohmann::ordered_json(nullptr)},
                       {"fitted_deg", f.angle_deg ? nlohmann::ordered_json(*f.angle_deg) : nlohmann::ordered_json(nullptr)},
                       {"weight", f.weight},
                       {"residual_sigma", f.residual_sigma},
                       {"outlier", f.outlier}});
    }
  } else if (rec && (!cal.roll_angles_deg.empty() || !cal.azimuth_angles_deg.empty())) {
    auto& steps = j["steps"];
    steps = nlohmann::ordered_json::array();
    for (Rotation r : {Rotation::Roll, Rotation::Azimuth}) {
      const auto idx = rec->steps_of(r);
      const auto& fitted = r == Rotation::Roll ? cal.roll_angles_deg : cal.azimuth_angles_deg;
      for (std::size_t s = 0; s < idx.size() && s < fitted.size(); ++s) {
        nlohmann::ordered_json st;
        st["rotation"] = to_string(r);
        st["step"] = rec->steps[idx[s]].index;
        st["nominal_deg"] = rec->steps[idx[s]].nominal_deg ? nlohmann::ordered_json(*rec->steps[idx[s]].nominal_deg)
                                                           : nlohmann::ordered_json(nullptr);
        st["fitted_deg"] = fitted[s];
        steps.push_back(st);
      }
    }
  }
  if (!cal.observability.empty()) {
    auto& obs = j["observability"];
    obs = nlohmann::ordered_json::array();
    for (const auto& o : cal.observability) {
      nlohmann::ordered_json e{{"parameter", o.parameter}, {"status", o.status}};
      if (o.status == "determined") {
        const bool angle = o.parameter.find("misalignment") != std::string::npos ||
                           o.parameter.find("pointing") != std::string::npos || o.parameter.find("tilt") != std::string::npos ||
                           o.parameter.find("start") != std::string::npos;
        e[angle ? "sigma_deg" : "sigma"] = angle ? rad2deg(o.sigma) : o.sigma;
      } else {
        e["note"] = o.note;
      }
      obs.push_back(e);
    }
  }
  auto& flags = j["flags"];
  flags = nlohmann::ordered_json::array();
  for (const auto& f : cal.flags) flags.push_back({{"code", f.code}, {"message", f.message}});
  j["solver"] = {{"iterations", cal.iterations},
                 {"final_cost", cal.final_cost},
                 {"residuals", cal.num_residuals},
                 {"parameters", cal.num_parameters}};
  return j.dump(2) + "\n";
}

Calibration calibration_from_json(std::string_view text, const std::string& source) {
  nlohmann::json j = detail::parse_json(text, source);
  auto bad = [&](const std::string& what) { return InputError(source, 0, 0, what); };
  if (!j.is_object() || j.value("format", "") != "hddcal.calibration.v1")
    throw bad("not an hddcal calibration (expected \"format\": \"hddcal.calibration.v1\")");
  if (!j.contains("sensors") || !j["sensors"].is_object()) throw bad("missing object 'sensors'");
  Calibration cal;
  cal.method = j.value("method", "");
  cal.model = j.value("model", "rotations");
  cal.roll_reference = j.value("roll_reference", "housing");
  try {
    for (const auto& [name, s] : j["sensors"].items()) {
      TriadCalibration t;
      t.triad.name = name;
      const std::string unit = s.at("unit").get<std::string>();
      t.triad.kind = unit == "mg" ? TriadKind::Accelerometer : TriadKind::Magnetometer;
      const auto& m = s.at("misalignment_deg");
      t.angles_rad = Eigen::Vector3d(deg2rad(m.at("azimuth").get<double>()), deg2rad(m.at("pitch").get<double>()),
                                     deg2rad(m.at("roll").get<double>()));
      const auto& o = s.at("offset");
      if (!o.is_array() || o.size() != 3) throw bad(fmt::format("sensors.{}.offset: expected three numbers", name));
      t.offset = Eigen::Vector3d(o[0].get<double>(), o[1].get<double>(), o[2].get<double>());
      if (s.contains("covariance")) {
        const auto& rows = s["covariance"].at("matrix");
        const double d = deg2rad(1.0);
        for (int r = 0; r < 6; ++r)
          for (int c = 0; c < 6; ++c)
            t.covariance(r, c) = rows.at(r).at(c).get<double>() * (r < 3 ? d : 1.0) * (c < 3 ? d : 1.0);
      } else if (s.contains("sigma_deg")) {
        const auto& sg = s["sigma_deg"];
        const double v[3] = {sg.at("azimuth").get<double>(), sg.at("pitch").get<double>(), sg.at("roll").get<double>()};
        for (int a = 0; a < 3; ++a) t.covariance(a, a) = deg2rad(v[a]) * deg2rad(v[a]);
      }
      t.residual_rms = s.value("residual_rms", 0.0);
      t.noise_sigma = s.value("noise_sigma", 0.0);
      if (s.contains("scalar") && s["scalar"].contains("matrix_K")) {
        const auto& k = s["scalar"]["matrix_K"];
        Eigen::Matrix3d K;
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) K(r, c) = k.at(r).at(c).get<double>();
        if (!(K.determinant() > 0)) throw bad(fmt::format("sensors.{}.scalar.matrix_K: not an invertible scalar matrix", name));
        t.scalar_K = K;
      }
      if (s.contains("field_W")) {
        const auto& f = s["field_W"];
        t.field_W = Eigen::Vector3d(f.at(0).get<double>(), f.at(1).get<double>(), f.at(2).get<double>());
      }
      cal.triads.push_back(t);
    }
    // Optional diagnostics: the fitted step angles (in steps_of() order), the tilt, the flags.
    if (j.contains("steps") && cal.model != "general")
      for (const auto& st : j["steps"]) {
        const std::string r = st.at("rotation").get<std::string>();
        if (r != "roll" && r != "azimuth") throw bad("steps: rotation '" + r + "' is not roll or azimuth");
        (r == "roll" ? cal.roll_angles_deg : cal.azimuth_angles_deg).push_back(st.at("fitted_deg").get<double>());
      }
    if (j.contains("turntable_tilt_deg")) {
      const auto& t = j["turntable_tilt_deg"];
      cal.tilt_deg = Eigen::Vector2d(t.at(0).get<double>(), t.at(1).get<double>());
    }
    if (j.contains("flags"))
      for (const auto& f : j["flags"]) cal.flags.push_back({f.at("code").get<std::string>(), f.value("message", "")});
    if (j.contains("solver")) {
      const auto& sv = j["solver"];
      cal.iterations = sv.value("iterations", 0);
      cal.final_cost = sv.value("final_cost", 0.0);
      cal.num_residuals = sv.value("residuals", std::size_t{0});
      cal.num_parameters = sv.value("parameters", std::size_t{0});
    }
  } catch (const nlohmann::json::exception& e) {
    throw bad(std::string("bad calibration: ") + e.what());
  }
  // The accelerometer first, as in a Recording.
  std::stable_partition(cal.triads.begin(), cal.triads.end(),
                        [](const TriadCalibration& t) { return t.triad.kind == TriadKind::Accelerometer; });
  return cal;
}

Calibration read_calibration(const std::filesystem::path& path) {
  return calibration_from_json(csv::read_text(path), path.string());
}

}  // namespace hddcal
