// The native module hddcal._hddcal: the library's calibration, simulation, survey and tracking
// for Python, on numpy arrays. A thin layer: every computation is the C++ library's; this file
// only converts arrays and dicts at the edge (calibrations travel as the JSON of formats.md,
// parsed into plain dicts), and turns the library's typed errors into Python exceptions.
#include <pybind11/numpy.h>
#include <glog/logging.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "hddcal/core/calendar_date.hpp"
#include "hddcal/io/site_reference_json.hpp"
#include "hddcal/io/bore_stations_csv.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/io/path_fixes.hpp"
#include "hddcal/estimation/calibrate.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/simulation/simulation.hpp"
#include "hddcal/navigation/survey/survey.hpp"
#include "hddcal/navigation/survey/survey_uncertainty.hpp"
#include "hddcal/navigation/survey/survey_pipeline.hpp"
#include "hddcal/navigation/tracking/tracking_pipeline.hpp"
#include "hddcal/io/bha_json.hpp"
#include "hddcal/navigation/tracking/tracking.hpp"
#include "hddcal/navigation/tracking/demodulation.hpp"
#include "hddcal/navigation/tracking/epoch_fix.hpp"
#include "hddcal/navigation/survey/geomagnetic_model.hpp"
#include "hddcal/navigation/horizontal_ellipse.hpp"
#include "hddcal/navigation/borepath/path_pipeline.hpp"
#include "hddcal/navigation/borepath/path_uncertainty.hpp"
#include "hddcal/navigation/borepath/tool_model.hpp"

namespace py = pybind11;
using namespace hddcal;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- arrays ---------------------------------------------------------------------------------

/// An (n, k, 3) array as n rows of k vectors; a (k, 3) array is one row. Throws ArgumentError.
std::vector<std::vector<Eigen::Vector3d>> rows_of_vectors(const Array& a, const char* what, std::size_t k) {
  py::buffer_info b = a.request();
  std::size_t n = 1;
  if (b.ndim == 3) n = static_cast<std::size_t>(b.shape[0]);
  const bool ok = (b.ndim == 3 && b.shape[1] == static_cast<py::ssize_t>(k) && b.shape[2] == 3) ||
                  (b.ndim == 2 && b.shape[0] == static_cast<py::ssize_t>(k) && b.shape[1] == 3);
  if (!ok) throw ArgumentError(std::string(what) + ": expected an array of shape (n, " + std::to_string(k) + ", 3)");
  const double* p = static_cast<const double*>(b.ptr);
  std::vector<std::vector<Eigen::Vector3d>> out(n, std::vector<Eigen::Vector3d>(k));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < k; ++j, p += 3) out[i][j] = Eigen::Vector3d(p[0], p[1], p[2]);
  return out;
}

/// An (n, 3) array (or one 3-vector, repeated n times); n = 0 takes any number of rows.
std::vector<Eigen::Vector3d> vectors_of(const Array& a, const char* what, std::size_t n) {
  py::buffer_info b = a.request();
  const double* p = static_cast<const double*>(b.ptr);
  if (b.ndim == 1 && b.shape[0] == 3)
    return std::vector<Eigen::Vector3d>(std::max<std::size_t>(n, 1), Eigen::Vector3d(p[0], p[1], p[2]));
  if (n == 0 && b.ndim == 2 && b.shape[1] == 3) n = static_cast<std::size_t>(b.shape[0]);  // any count
  if (b.ndim != 2 || b.shape[1] != 3 || static_cast<std::size_t>(b.shape[0]) != n)
    throw ArgumentError(std::string(what) + ": expected a 3-vector or an array of shape (" + std::to_string(n) + ", 3)");
  std::vector<Eigen::Vector3d> out(n);
  for (std::size_t i = 0; i < n; ++i, p += 3) out[i] = Eigen::Vector3d(p[0], p[1], p[2]);
  return out;
}

Array to_array(const std::vector<std::vector<Eigen::Vector3d>>& rows, std::size_t k) {
  Array a({static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(k), py::ssize_t{3}});
  double* p = a.mutable_data();
  for (const auto& r : rows)
    for (const auto& v : r) *p++ = v[0], *p++ = v[1], *p++ = v[2];
  return a;
}

Array to_array(const std::vector<Eigen::Vector3d>& v) {
  Array a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  double* p = a.mutable_data();
  for (const auto& x : v) *p++ = x[0], *p++ = x[1], *p++ = x[2];
  return a;
}

/// A (3, 3) matrix per item: an array (n, 3, 3).
Array to_array(const std::vector<Eigen::Matrix3d>& v) {
  Array a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}, py::ssize_t{3}});
  double* p = a.mutable_data();
  for (const auto& c : v)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) *p++ = c(i, j);
  return a;
}

Array to_array(const std::vector<double>& v) {
  Array a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

// ---- calibrations as dicts ------------------------------------------------------------------

/// A str or os.PathLike as a path string (os.fspath).
std::string path_of(const py::object& p) {
  return py::str(py::module_::import("os").attr("fspath")(p)).cast<std::string>();
}

/// A number as text that reads back to the same double.
std::string fmt_g(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

py::object json_loads(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

/// A calibration from a dict (the JSON of formats.md) or a path to a calibration file.
Calibration calibration_of(const py::object& c) {
  if (py::isinstance<py::str>(c) || py::hasattr(c, "__fspath__"))
    return read_calibration(path_of(c));
  if (!py::isinstance<py::dict>(c)) throw ArgumentError("calibration: expected a dict (hddcal.calibration.v1) or a path");
  const std::string text = py::module_::import("json").attr("dumps")(c).cast<std::string>();
  return calibration_from_json(text, "<calibration dict>");
}

std::optional<Calibration> optional_calibration(const py::object& c) {
  if (c.is_none()) return std::nullopt;
  return calibration_of(c);
}

/// The unit's triads by name: given, else those of the calibration, else acc, mag1..magN.
std::vector<Triad> triads_of(const std::optional<std::vector<std::string>>& names, const Calibration* cal,
                             std::size_t count) {
  std::vector<Triad> t;
  if (names) {
    for (const auto& n : *names)
      t.push_back({n, n.rfind("acc", 0) == 0 ? TriadKind::Accelerometer : TriadKind::Magnetometer});
  } else if (cal && cal->triads.size() == count) {
    for (const auto& c : cal->triads) t.push_back(c.triad);
  } else {
    t.push_back({"acc", TriadKind::Accelerometer});
    for (std::size_t i = 1; i < count; ++i) t.push_back({"mag" + std::to_string(i), TriadKind::Magnetometer});
  }
  if (t.size() != count) throw ArgumentError("triads: " + std::to_string(t.size()) + " names for " + std::to_string(count) + " triads in the readings");
  return t;
}

std::size_t triads_in(const Array& a) {
  const auto b = a.request();
  if (b.ndim == 3) return static_cast<std::size_t>(b.shape[1]);
  if (b.ndim == 2) return static_cast<std::size_t>(b.shape[0]);
  throw ArgumentError("readings: expected an array of shape (n, triads, 3)");
}

StepKind rotation_of(const std::string& s) {
  if (const auto kind = step_kind_from_string(s)) return *kind;
  throw ArgumentError("rotation: '" + s + "' is not roll, azimuth or static");
}

// ---- Recording ------------------------------------------------------------------------------

Recording make_recording(const std::vector<std::string>& triads, const std::vector<std::string>& rotation,
                         const Array& readings, const std::optional<std::vector<std::string>>& group,
                         const std::optional<Array>& nominal_deg, const std::optional<Array>& time_s,
                         const std::string& source) {
  Recording r;
  r.source = source;
  r.triads = triads_of(triads, nullptr, triads.size());
  const auto rows = rows_of_vectors(readings, "readings", triads.size());
  const std::size_t n = readings.request().ndim == 3 ? rows.size() : 1;
  if (rotation.size() != n) throw ArgumentError("rotation: one entry per step expected");
  if (group && group->size() != n) throw ArgumentError("group: one entry per step expected");
  auto column = [n](const std::optional<Array>& a, const char* what) {
    std::vector<double> v(n, kNaN);
    if (a) {
      if (a->size() != static_cast<py::ssize_t>(n)) throw ArgumentError(std::string(what) + ": one entry per step expected");
      std::copy(a->data(), a->data() + n, v.begin());
    }
    return v;
  };
  const auto nominal = column(nominal_deg, "nominal_deg"), time = column(time_s, "time_s");
  std::map<std::pair<StepKind, std::string>, int> counter;
  for (std::size_t i = 0; i < n; ++i) {
    Step s;
    s.rotation = rotation_of(rotation[i]);
    if (group) s.group = (*group)[i];
    s.index = counter[{s.rotation, s.group}]++;
    if (std::isfinite(nominal[i])) s.nominal_deg = nominal[i];
    if (std::isfinite(time[i])) s.time_s = time[i];
    s.readings = rows[i];
    r.steps.push_back(std::move(s));
  }
  r.sort_steps();
  return r;
}

template <class F>
Array step_column(const Recording& r, F f) {
  std::vector<double> v;
  for (const auto& s : r.steps) v.push_back(f(s));
  return to_array(v);
}

// ---- survey and track results ---------------------------------------------------------------

/// The interference estimate as a dict: mode, terms (name, unit, value, sigma,
/// sigma_calibration, prior_sigma, determined, why), field_H_nT per magnetometer,
/// stations_rejected, notes.
py::dict interference_dict(const InterferenceEstimate& e) {
  py::dict d;
  d["mode"] = to_string(e.mode);
  py::list terms;
  for (const auto& t : e.terms) {
    py::dict x;
    x["name"] = t.name, x["unit"] = t.unit, x["value"] = t.value, x["sigma"] = t.sigma;
    x["sigma_calibration"] = t.sigma_calibration;
    x["prior_sigma"] = t.prior_sigma, x["determined"] = t.determined, x["why"] = t.why;
    terms.append(x);
  }
  d["terms"] = terms;
  py::dict field;
  for (std::size_t k = 0; k < e.triads.size(); ++k)
    if (!e.field_map[k].isZero()) field[py::str(e.triads[k])] = to_array(std::vector<double>{e.field_at(k)[0], e.field_at(k)[1], e.field_at(k)[2]});
  d["field_H_nT"] = field;
  std::vector<std::string> rejected;
  for (const auto& st : e.stations)
    if (st.rejected) rejected.push_back(st.label);
  d["stations_rejected"] = rejected;
  d["notes"] = e.notes;
  return d;
}

/// The stations of survey(): rows of readings with each row's temperature (°C; unset: none).
SensorLog station_log(const std::vector<Triad>& triads, const std::vector<std::vector<Eigen::Vector3d>>& rows,
                      const std::vector<std::optional<double>>& temperature_c) {
  if (!temperature_c.empty() && temperature_c.size() != rows.size())
    throw ArgumentError("temperature_c: " + std::to_string(temperature_c.size()) + " values for " + std::to_string(rows.size()) + " stations");
  SensorLog log;
  log.source = "readings";
  log.triads = triads;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    SensorLog::Row r;
    r.line = i + 1;
    r.readings = rows[i];
    if (!temperature_c.empty()) r.temperature_c = temperature_c[i];
    log.rows.push_back(std::move(r));
  }
  return log;
}

py::dict survey_rows(const SensorLog& log, const Calibration* cal, const SurveyRunOptions& o) {
  const std::size_t n = log.rows.size();
  SurveyRun run;
  {
    py::gil_scoped_release nogil;
    run = survey_run(log, cal, o);
  }
  std::vector<double> az, pitch, roll, inc, g, b, dip, dg, db, ddip, s_az, s_inc, s_tf, az_u;
  const std::size_t nm = run.stations.empty() ? 0 : run.stations.front().station.azimuth_per_mag.size();
  Array am({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(nm)});
  py::array_t<bool> pa(static_cast<py::ssize_t>(n));
  std::vector<std::string> thermal;
  for (std::size_t i = 0; i < run.stations.size(); ++i) {
    const SurveyStation& s = run.stations[i].station;
    az.push_back(rad2deg(s.orientation.azimuth));
    pitch.push_back(rad2deg(s.orientation.pitch));
    roll.push_back(rad2deg(s.orientation.roll));
    inc.push_back(rad2deg(s.orientation.inclination()));
    g.push_back(s.gravity_mg), b.push_back(s.field_nT), dip.push_back(rad2deg(s.dip));
    dg.push_back(s.gravity_error_mg.value_or(kNaN));
    db.push_back(s.field_error_nT.value_or(kNaN));
    ddip.push_back(s.dip_error_deg.value_or(kNaN));
    for (std::size_t k = 0; k < nm; ++k) am.mutable_data()[i * nm + k] = rad2deg(s.azimuth_per_mag[k]);
    pa.mutable_data()[i] = s.pass;
    const auto& sg = run.stations[i].sigma;
    s_az.push_back(sg ? rad2deg(sg->azimuth) : kNaN);
    s_inc.push_back(sg ? rad2deg(sg->inclination) : kNaN);
    s_tf.push_back(sg ? rad2deg(sg->toolface) : kNaN);
    const auto& u = run.stations[i].uncorrected;
    az_u.push_back(rad2deg(u ? u->orientation.azimuth : s.orientation.azimuth));
    thermal.push_back(to_string(run.stations[i].thermal));
  }
  py::dict d;
  d["azimuth_deg"] = to_array(az), d["pitch_deg"] = to_array(pitch), d["roll_deg"] = to_array(roll);
  d["inclination_deg"] = to_array(inc);
  d["gravity_mg"] = to_array(g), d["field_nT"] = to_array(b), d["dip_deg"] = to_array(dip);
  d["sigma_azimuth_deg"] = to_array(s_az), d["sigma_inclination_deg"] = to_array(s_inc);
  d["sigma_toolface_deg"] = to_array(s_tf);
  d["azimuth_per_mag_deg"] = am;
  d["gravity_error_mg"] = to_array(dg), d["field_error_nT"] = to_array(db), d["dip_error_deg"] = to_array(ddip);
  d["pass"] = pa;
  d["azimuth_uncorrected_deg"] = to_array(az_u);
  d["thermal"] = cal && cal->thermal ? py::object(py::cast(thermal)) : py::object(py::none());
  d["interference"] = run.interference.empty() ? py::object(py::none()) : py::object(interference_dict(run.interference));
  return d;
}

/// A BHA from a dict of the hddcal.bha.v1 layout or a path to one.
std::optional<BhaGeometry> bha_of(const py::object& bha) {
  if (bha.is_none()) return std::nullopt;
  if (py::isinstance<py::str>(bha) || py::hasattr(bha, "__fspath__")) return read_bha(py::str(bha).cast<std::string>());
  py::dict d = bha.cast<py::dict>();
  if (!d.contains("format")) d["format"] = "hddcal.bha.v1";
  const std::string text = py::module_::import("json").attr("dumps")(d).cast<std::string>();
  return parse_bha(text, "bha");
}

void register_errors(py::module_& m) {
  static py::exception<Error> error(m, "Error", PyExc_RuntimeError);
  static py::exception<ArgumentError> argument(m, "ArgumentError", error.ptr());
  static py::exception<SolverError> solver(m, "SolverError", error.ptr());
  static py::exception<ObservabilityError> observability(m, "ObservabilityError", error.ptr());
  static py::exception<InputError> input(m, "InputError", error.ptr());
  static py::exception<InconsistentError> inconsistent(m, "InconsistentError", error.ptr());
  error.doc() = "Base of every error hddcal raises.";
  argument.doc() = "An invalid argument or option (not a data problem).";
  solver.doc() = "The numerical solver failed (no convergence, non-finite cost).";
  observability.doc() = "The recording cannot determine a parameter; the message names it.";
  inconsistent.doc() = "The inputs contradict each other or their model beyond their sigma; no answer is given.";
  input.doc() = "Bad input data. Attributes: file, line, column (1-based; 0 = not applicable), message.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      py::object exc = py::handle(input.ptr())(e.what());
      exc.attr("file") = e.file(), exc.attr("line") = e.line(), exc.attr("column") = e.column();
      exc.attr("message") = e.message();
      PyErr_SetObject(input.ptr(), exc.ptr());
    } catch (const ObservabilityError& e) {
      observability(e.what());
    } catch (const InconsistentError& e) {
      inconsistent(e.what());
    } catch (const SolverError& e) {
      solver(e.what());
    } catch (const ArgumentError& e) {
      argument(e.what());
    } catch (const Error& e) {
      error(e.what());
    }
  });
}

/// The Recording class and the procedure reader and writer (core, io).
void bind_recordings(py::module_& m) {
  py::class_<Recording>(m, "Recording", R"doc(
A procedure recording (formats.md): one step per static position, readings per triad in the
triad's own unit (mg for the accelerometer, nT for magnetometers), in the sensor frame. Steps
are kept sorted by (rotation, group, index).)doc")
      .def(py::init(&make_recording), py::arg("triads"), py::arg("rotation"), py::arg("readings"), py::kw_only(),
           py::arg("group") = py::none(), py::arg("nominal_deg") = py::none(), py::arg("time_s") = py::none(),
           py::arg("source") = "python",
           R"doc(Builds a recording from arrays.

triads: names of the triads, accelerometer first ("acc", "mag1", "mag2").
rotation: per step "roll", "azimuth" or "static".
readings: array (steps, triads, 3), mg or nT, sensor frame.
group: per step roll-group label; nominal_deg: per step nominal angle (deg, NaN = none);
time_s: per step time (s, NaN = none).)doc")
      .def_readonly("source", &Recording::source, "File name or description.")
      .def_property_readonly("triads", [](const Recording& r) {
          std::vector<std::string> v;
          for (const auto& t : r.triads) v.push_back(t.name);
          return v; }, "Triad names, accelerometer first.")
      .def_property_readonly("units", [](const Recording& r) {
          std::vector<std::string> v;
          for (const auto& t : r.triads) v.push_back(t.unit());
          return v; }, "Unit per triad: 'mg' or 'nT'.")
      .def_property_readonly("rotation", [](const Recording& r) {
          std::vector<std::string> v;
          for (const auto& s : r.steps) v.push_back(to_string(s.rotation));
          return v; }, "Per step: 'roll', 'azimuth' or 'static'.")
      .def_property_readonly("group", [](const Recording& r) {
          std::vector<std::string> v;
          for (const auto& s : r.steps) v.push_back(s.group);
          return v; }, "Per step: roll-group label ('' without the column).")
      .def_property_readonly("index", [](const Recording& r) {
          return step_column(r, [](const Step& s) { return double(s.index); }).attr("astype")("int64"); },
          "Per step: order within its rotation and group, from 0.")
      .def_property_readonly("nominal_deg", [](const Recording& r) {
          return step_column(r, [](const Step& s) { return s.nominal_deg.value_or(kNaN); }); },
          "Per step: nominal angle (deg), NaN where not recorded.")
      .def_property_readonly("time_s", [](const Recording& r) {
          return step_column(r, [](const Step& s) { return s.time_s.value_or(kNaN); }); },
          "Per step: time (s), NaN where not recorded.")
      .def_property_readonly("line", [](const Recording& r) {
          return step_column(r, [](const Step& s) { return double(s.line); }).attr("astype")("int64"); },
          "Per step: 1-based line in the source file (0 if synthetic).")
      .def_property_readonly("readings", [](const Recording& r) {
          std::vector<std::vector<Eigen::Vector3d>> rows;
          for (const auto& s : r.steps) rows.push_back(s.readings);
          return to_array(rows, r.triads.size()); }, "Array (steps, triads, 3): mg or nT, sensor frame.")
      .def("to_csv", &recording_to_csv, "The recording as procedure CSV text (formats.md).")
      .def("__len__", [](const Recording& r) { return r.steps.size(); })
      .def("__repr__", [](const Recording& r) {
        return "<hddcal.Recording '" + r.source + "': " + std::to_string(r.steps.size()) + " steps, " +
               std::to_string(r.triads.size()) + " triads>"; });

  m.def("read_procedure", [](const py::object& path) {
        return read_procedure(path_of(path)); },
        py::arg("path"), "Reads a procedure recording (CSV, formats.md). Raises InputError naming file:line:column.");
  m.def("write_procedure", [](const Recording& r, const py::object& path) {
        write_file_atomic(path_of(path), recording_to_csv(r)); },
        py::arg("recording"), py::arg("path"), "Writes a procedure recording (CSV) atomically.");
}

/// calibrate, load_calibration, correct (estimation).
/// calibrate's `nonlinear`: "auto", "off" or {triad: degree or "D+xy"}.
void set_nonlinear(MlOptions& o, const py::object& nonlinear) {
  if (py::isinstance<py::str>(nonlinear)) {
    const auto text = nonlinear.cast<std::string>();
    if (text == "off") o.nonlinear_auto = false;
    else if (text != "auto") throw ArgumentError("nonlinear: '" + text + "' is not auto, off or a dict of degrees");
  } else if (py::isinstance<py::dict>(nonlinear)) {
    for (const auto& [name, terms] : nonlinear.cast<py::dict>())
      o.nonlinear_shape.emplace_back(py::str(name).cast<std::string>(), parse_nonlinear_shape(py::str(terms).cast<std::string>()));
  } else {
    throw ArgumentError("nonlinear: expected \"auto\", \"off\" or a dict {triad: degree or \"4+xy\"}");
  }
}

/// A procedure: a Recording, or the path of a procedure CSV (read and checked as the CLI does).
Recording recording_of(const py::object& recording) {
  if (py::isinstance<Recording>(recording)) return recording.cast<Recording>();
  if (py::isinstance<py::str>(recording) || py::hasattr(recording, "__fspath__")) return read_procedure(path_of(recording));
  throw ArgumentError("recording: expected a Recording or the path of a procedure CSV");
}

void bind_calibration(py::module_& m) {
  m.def("calibrate", [](const py::object& recording, const std::string& method, double acc_sigma_mg, double mag_sigma_nT,
                        bool estimate_tilt, bool compute_covariance, const std::string& scalar, double huber_sigma,
                        double gravity_mg, const py::object& nonlinear, const py::object& thermal,
                        std::optional<double> t_ref_c) {
        CalibrationOptions o;
        o.thermal.reference_c = t_ref_c;
        const auto m = method_from_string(method);
        if (!m) throw ArgumentError("method: '" + method + "' is not ml or paper");
        const auto sm = scalar_mode_from_string(scalar);
        if (!sm) throw ArgumentError("scalar: '" + scalar + "' is not on, off or auto");
        o.method = *m;
        o.ml.acc_sigma_mg = acc_sigma_mg, o.ml.mag_sigma_nT = mag_sigma_nT;
        o.ml.estimate_tilt = estimate_tilt, o.ml.compute_covariance = compute_covariance;
        o.ml.scalar = *sm;
        o.ml.huber_sigma = huber_sigma, o.ml.gravity_mg = gravity_mg;
        set_nonlinear(o.ml, nonlinear);
        o.paper.compute_covariance = compute_covariance;
        o.validate();
        const Recording r = recording_of(recording);
        const std::optional<Recording> chamber = thermal.is_none() ? std::nullopt : std::optional<Recording>(recording_of(thermal));
        if (!chamber && t_ref_c) throw ArgumentError("t_ref_c: only with a thermal recording");
        Calibration c;
        {
          py::gil_scoped_release nogil;
          c = chamber ? calibrate(r, *chamber, o) : calibrate(r, o);
        }
        return json_loads(calibration_to_json(c, &r)); },
        py::arg("recording"), py::arg("method") = "ml", py::kw_only(), py::arg("acc_sigma_mg") = 0.0,
        py::arg("mag_sigma_nT") = 0.0, py::arg("estimate_tilt") = true, py::arg("compute_covariance") = true,
        py::arg("scalar") = "auto", py::arg("huber_sigma") = MlOptions{}.huber_sigma,
        py::arg("gravity_mg") = MlOptions{}.gravity_mg, py::arg("nonlinear") = "auto", py::arg("thermal") = py::none(),
        py::arg("t_ref_c") = py::none(),
        R"doc(Calibrates the unit from a procedure recording (a Recording or a CSV path).

method: "ml" (joint maximum likelihood, default) or "paper" (Zikmund & Včelák eqs. 3, 6).
acc_sigma_mg, mag_sigma_nT: noise σ per component (mg, nT); 0 = estimate from the residuals.
scalar: "on", "off" or "auto" (on with static shots): also estimate sensitivities and
non-orthogonality; static shots, several roll groups or scalar="on" select the general model.
huber_sigma: robust loss threshold on |r|/σ per step (0 = least squares).
gravity_mg: gravity that sets the accelerometer's scale when scalar is on (mg).
nonlinear: the general model's non-linear terms: "auto" (cross-validation over the roll groups
chooses each triad's Legendre degree and cross-coupling), "off", or {triad: terms} to fix them,
terms a degree 1-4 or a string "D", "D+xy", "D+xz" (a cross-coupling x·y, y·z, z·x or x·z,
y·x, z·y, core/nonlinearity.hpp).
thermal: a thermal chamber recording (a Recording or a CSV path: static shots with
temperature_c at several temperatures): each triad's offset and sensitivity drift as
polynomials in T − T_ref, the degrees chosen by leaving one temperature out (the calibration's
"thermal"). t_ref_c: the procedure's temperature (°C; default its temperature_c column).
Returns the calibration as a dict: the JSON of formats.md ("hddcal.calibration.v1"), angles in
degrees, offsets in the triad's unit, misalignment C_sensor_housing per triad.
Raises ObservabilityError when the recording cannot determine the parameters.)doc");
}

/// load_calibration, correct (io, core).
void bind_calibration_io(py::module_& m) {
  m.def("load_calibration", [](const py::object& path) {
        const Calibration c = read_calibration(path_of(path));
        return json_loads(calibration_to_json(c)); },
        py::arg("path"), "Reads a calibration JSON file (validated) as a dict.");

  m.def("correct", [](const py::object& calibration, const std::string& triad, const Array& readings) {
        const Calibration c = calibration_of(calibration);
        const TriadCalibration& t = c.triad(triad);
        const auto b = readings.request();
        const std::size_t n = b.ndim == 2 ? static_cast<std::size_t>(b.shape[0]) : 1;
        if (!((b.ndim == 2 && b.shape[1] == 3) || (b.ndim == 1 && b.shape[0] == 3)))
          throw ArgumentError("readings: expected an array of shape (n, 3)");
        std::vector<Eigen::Vector3d> out;
        for (const auto& v : vectors_of(Array(readings).reshape({py::ssize_t(n), py::ssize_t{3}}), "readings", n))
          out.push_back(t.to_housing(v));
        Array a = to_array(out);
        return b.ndim == 1 ? Array(a.reshape({py::ssize_t{3}})) : a; },
        py::arg("calibration"), py::arg("triad"), py::arg("readings"),
        R"doc(Corrected readings of one triad in the housing frame H: f_H = C_sensor_housingᵀ K⁻¹ (m − o), K = I without a scalar calibration.

readings: array (n, 3) or (3,), the triad's unit (mg or nT), sensor frame. Returns the same shape.)doc");
}

/// simulate (simulation).
void bind_simulation(py::module_& m) {
  const SimulationSpec d;
  m.def("simulate", [](const std::string& preset, std::uint64_t seed, int roll_steps, int azimuth_steps,
                       double acc_noise_mg, double mag_noise_nT, double step_error_deg, double tilt_deg,
                       double pointing_nT, double gradient_nT, double drift_nT, double gravity_mg, bool blank_angles) {
        SimulationSpec s = simulation_preset(preset_from_string(preset), seed);
        s.seed = seed, s.roll_steps = roll_steps, s.azimuth_steps = azimuth_steps;
        s.acc_noise_mg = acc_noise_mg, s.mag_noise_nT = mag_noise_nT, s.step_error_deg = step_error_deg;
        s.tilt_deg = tilt_deg, s.pointing_nT = pointing_nT, s.gradient_nT = gradient_nT, s.drift_nT = drift_nT;
        s.gravity_mg = gravity_mg, s.blank_angles = blank_angles;
        const Simulation sim = simulate_procedure(s);
        return py::make_tuple(sim.recording, json_loads(truth_to_json(sim))); },
        py::arg("preset") = "paper", py::arg("seed") = 1, py::kw_only(), py::arg("roll_steps") = d.roll_steps,
        py::arg("azimuth_steps") = d.azimuth_steps, py::arg("acc_noise_mg") = d.acc_noise_mg,
        py::arg("mag_noise_nT") = d.mag_noise_nT, py::arg("step_error_deg") = d.step_error_deg,
        py::arg("tilt_deg") = d.tilt_deg, py::arg("pointing_nT") = d.pointing_nT, py::arg("gradient_nT") = d.gradient_nT,
        py::arg("drift_nT") = d.drift_nT, py::arg("gravity_mg") = d.gravity_mg, py::arg("blank_angles") = d.blank_angles,
        R"doc(Simulates the paper's procedure (a roll turn, then an azimuth turn).

preset: "paper" (Table 1 misalignments), "random" (uniform ±3°) or "aligned".
The conditions are σ values: noise per step (mg, nT), step angles about nominal (deg), turntable
tilt per axis component (deg), x field from pointing off magnetic West (nT), each
magnetometer's own field (nT), linear drift per rotation (nT). Returns (Recording, truth dict)
with the truth in the layout of the shared examples' *.truth.json (angles in degrees).)doc");
}

/// survey (navigation).
void bind_survey(py::module_& m) {
  m.def("survey", [](const py::object& readings, const py::object& calibration,
                     const std::optional<std::vector<std::string>>& triads, std::optional<double> reference_field_nT,
                     std::optional<double> reference_dip_deg, std::optional<double> reference_gravity_mg,
                     double acc_sigma_mg, double mag_sigma_nT, const std::string& interference, const py::object& bha,
                     std::optional<double> reference_field_sigma_nT, std::optional<double> reference_dip_sigma_deg,
                     const std::optional<std::vector<std::optional<double>>>& temperature_c) {
        const std::optional<Calibration> cal = optional_calibration(calibration);
        SurveyRunOptions o;
        o.survey.reference_field_nT = reference_field_nT, o.survey.reference_dip_deg = reference_dip_deg;
        o.survey.reference_gravity_mg = reference_gravity_mg;
        o.acc_sigma_mg = acc_sigma_mg, o.mag_sigma_nT = mag_sigma_nT;
        o.reference_field_sigma_nT = reference_field_sigma_nT, o.reference_dip_sigma_deg = reference_dip_sigma_deg;
        const auto mode = interference_mode_from_string(interference);
        if (!mode) throw ArgumentError("interference: auto, dual, msa or off");
        o.interference.mode = *mode;
        o.interference.bha = bha_of(bha);
        o.validate();
        const std::vector<std::optional<double>> temps = temperature_c.value_or(std::vector<std::optional<double>>{});
        if (py::isinstance<py::str>(readings) || py::hasattr(readings, "__fspath__")) {
          if (temperature_c) throw ArgumentError("temperature_c: a recording file carries its own temperature_c column");
          return survey_rows(read_sensor_log(path_of(readings)), cal ? &*cal : nullptr, o);
        }
        if (py::isinstance<Recording>(readings)) {
          const Recording& r = readings.cast<const Recording&>();
          std::vector<std::vector<Eigen::Vector3d>> rows;
          std::vector<std::optional<double>> own;
          for (const auto& s : r.steps) rows.push_back(s.readings), own.push_back(s.temperature_c);
          return survey_rows(station_log(r.triads, rows, temperature_c ? temps : own), cal ? &*cal : nullptr, o);
        }
        const Array a = readings.cast<Array>();
        const std::size_t k = triads_in(a);
        return survey_rows(station_log(triads_of(triads, cal ? &*cal : nullptr, k), rows_of_vectors(a, "readings", k), temps),
                           cal ? &*cal : nullptr, o); },
        py::arg("readings"), py::arg("calibration") = py::none(), py::kw_only(), py::arg("triads") = py::none(),
        py::arg("reference_field_nT") = py::none(), py::arg("reference_dip_deg") = py::none(),
        py::arg("reference_gravity_mg") = py::none(), py::arg("acc_sigma_mg") = 0.0, py::arg("mag_sigma_nT") = 0.0,
        py::arg("interference") = "off", py::arg("bha") = py::none(), py::arg("reference_field_sigma_nT") = py::none(),
        py::arg("reference_dip_sigma_deg") = py::none(), py::arg("temperature_c") = py::none(),
        R"doc(Surveys stations: orientation from corrected gravity and field, and the quality checks.

readings: a Recording, the path of a recording (CSV, its temperature_c column used), or an
array (n, triads, 3) of raw readings (mg, nT; sensor frame), accelerometer first.
calibration: a dict or a path; None uses the raw readings.
temperature_c: each station's temperature (°C; None for one without), for a calibration with
thermal terms (calibrate(thermal=...)): each reading is compensated at its temperature and
"thermal" says how ("compensated", "no_temperature": read at T_ref, "outside_range"); a
Recording's own temperature_c is used when not given.
References not given come from the calibration's estimated field and gravity.
Returns a dict of arrays: azimuth_deg (clockwise from magnetic North), pitch_deg (nose up),
roll_deg, inclination_deg (drilling: from the downward vertical, 90° + pitch), gravity_mg,
field_nT, dip_deg, azimuth_per_mag_deg (n, magnetometers), the errors
against the references (NaN without one), pass, and the 1σ sigma_azimuth_deg,
sigma_inclination_deg, sigma_toolface_deg: the readings' noise (acc_sigma_mg, mag_sigma_nT in
mg, nT; 0 = the calibration's estimate) and the calibration's covariance propagated (NaN
when no noise is known).
interference: "auto", "dual", "msa" or "off": the drill string's interference estimated from
all the stations at once (the magnetometers' difference, the reference's total field and dip
with their σ reference_field_sigma_nT, reference_dip_sigma_deg, default the WMM2025's error
model) and corrected; bha: its geometry (a dict or a path, hddcal.bha.v1). Then
azimuth_uncorrected_deg beside and "interference": its terms with σ, which the run determines
and why not, the stations rejected, notes.)doc");
}

/// A tracking run as the dict of track() and track_log().
py::dict tracking_dict(const TrackRun& run) {
  std::vector<std::string> epochs, quality;
  std::vector<Eigen::Vector3d> pos, sig;
  std::vector<Eigen::Matrix3d> cov;
  std::vector<double> range, residual, az, pitch, roll, major, minor, ell, snr, freq, samples;
  const Eigen::Vector3d nan3 = Eigen::Vector3d::Constant(kNaN);
  for (const auto& e : run.epochs) {
    const CoilFix& f = e.fix;
    epochs.push_back(e.epoch), quality.push_back(e.quality.reasons());
    pos.push_back(f.position_N), range.push_back(f.range_m), residual.push_back(f.residual_nT);
    az.push_back(rad2deg(f.unit.azimuth)), pitch.push_back(rad2deg(f.unit.pitch)), roll.push_back(rad2deg(f.unit.roll));
    const auto& u = e.uncertainty;
    cov.push_back(u ? u->covariance_N : Eigen::Matrix3d::Constant(kNaN));
    sig.push_back(u ? u->sigma_N : nan3);
    major.push_back(u ? u->ellipse_major_m : kNaN), minor.push_back(u ? u->ellipse_minor_m : kNaN);
    ell.push_back(u ? u->ellipse_azimuth_deg : kNaN), snr.push_back(u ? u->snr : kNaN);
    freq.push_back(e.frequency_hz), samples.push_back(static_cast<double>(e.samples));
  }
  py::dict d;
  d["epoch"] = epochs, d["position_N"] = to_array(pos), d["covariance_N"] = to_array(cov), d["sigma_N"] = to_array(sig);
  d["range_m"] = to_array(range), d["residual_nT"] = to_array(residual);
  d["azimuth_deg"] = to_array(az), d["pitch_deg"] = to_array(pitch), d["roll_deg"] = to_array(roll);
  d["ellipse_major_m"] = to_array(major), d["ellipse_minor_m"] = to_array(minor), d["ellipse_azimuth_deg"] = to_array(ell);
  d["snr"] = to_array(snr), d["quality"] = quality;
  std::vector<std::string> thermal;
  for (const auto& e : run.epochs) thermal.push_back(to_string(e.thermal));
  const bool any = !run.epochs.empty() && run.epochs.front().thermal != ThermalStatus::None;
  d["thermal"] = any ? py::object(py::cast(thermal)) : py::object(py::none());
  if (run.from_log) d["coil_frequency_hz"] = to_array(freq), d["samples"] = to_array(samples);
  return d;
}

/// track, read_log, dipole_field (navigation).
void bind_track(py::module_& m) {
  m.def("track", [](const Array& earth, const Array& coil, const Array& moment_N, const py::object& calibration,
                    const std::optional<std::vector<std::string>>& triads, const std::optional<Array>& mag_positions_H,
                    const std::optional<Array>& initial_N, double coil_noise_nT, double acc_sigma_mg,
                    double mag_sigma_nT, double coil_moment_sigma, double mag_position_sigma_m,
                    const std::optional<std::vector<std::optional<double>>>& temperature_c) {
        const std::optional<Calibration> cal = optional_calibration(calibration);
        const std::size_t k = triads_in(earth);
        SensorLog log;
        log.source = "readings";
        log.triads = triads_of(triads, cal ? &*cal : nullptr, k);
        for (std::size_t j = 1; j < k; ++j) log.coils.push_back("coil" + std::to_string(j));
        const auto e = rows_of_vectors(earth, "earth", k);
        const auto c = rows_of_vectors(coil, "coil", k - 1);
        if (c.size() != e.size()) throw ArgumentError("coil: one row per epoch of earth expected");
        const auto m = vectors_of(moment_N, "moment_N", e.size());
        if (temperature_c && temperature_c->size() != e.size())
          throw ArgumentError("temperature_c: one value (or None) per epoch of earth expected");
        for (std::size_t i = 0; i < e.size(); ++i) {
          SensorLog::Row r;
          r.line = i + 1, r.readings = e[i], r.coil = c[i], r.coil_moment_N = m[i];
          if (temperature_c) r.temperature_c = (*temperature_c)[i];
          log.rows.push_back(std::move(r));
        }
        TrackRunOptions o;
        o.tracking.coil_noise_nT = coil_noise_nT;
        if (mag_positions_H) o.tracking.mag_positions_H = vectors_of(*mag_positions_H, "mag_positions_H", k - 1);
        if (initial_N) o.tracking.initial_N = vectors_of(*initial_N, "initial_N", 1).front();
        o.acc_sigma_mg = acc_sigma_mg, o.mag_sigma_nT = mag_sigma_nT;
        o.moment_rel_sigma = coil_moment_sigma, o.mag_position_sigma_m = mag_position_sigma_m;
        TrackRun run;
        {
          py::gil_scoped_release nogil;
          run = track_recording(log, cal ? &*cal : nullptr, o);
        }
        return tracking_dict(run); },
        py::arg("earth"), py::arg("coil"), py::arg("moment_N"), py::arg("calibration") = py::none(), py::kw_only(),
        py::arg("triads") = py::none(), py::arg("mag_positions_H") = py::none(), py::arg("initial_N") = py::none(),
        py::arg("coil_noise_nT") = TrackingOptions{}.coil_noise_nT, py::arg("acc_sigma_mg") = 0.0,
        py::arg("mag_sigma_nT") = 0.0, py::arg("coil_moment_sigma") = 0.0, py::arg("mag_position_sigma_m") = 0.0,
        py::arg("temperature_c") = py::none(),
        R"doc(Locates the excitation coil for each epoch (the pipeline `track` runs).

earth: array (n, triads, 3) of raw half-sum readings (mg, nT), accelerometer first.
coil: array (n, magnetometers, 3) of raw half-difference readings (nT).
moment_N: the coil's moment in N (A·m²): a 3-vector or an array (n, 3).
mag_positions_H: magnetometer positions in H (m), default ±0.5 m on the axis.
acc_sigma_mg, mag_sigma_nT: the Earth-field noise per reading (0 = the calibration's estimate);
coil_moment_sigma (relative), mag_position_sigma_m: the other input σ.
temperature_c: each epoch's temperature (°C; None for one without), for a calibration with
thermal terms: the readings compensated at it ("thermal" says how, as survey()).
Returns a dict: epoch, position_N (n, 3; m, north-east-down, coil relative to the reference
point), range_m, residual_nT, the unit's azimuth_deg/pitch_deg/roll_deg, quality ("ok" or
its reasons), and where the noise is known covariance_N (n, 3, 3; m²), sigma_N, the
horizontal 95 % ellipse (ellipse_major_m, ellipse_minor_m, ellipse_azimuth_deg) and snr (NaN
where unknown).)doc");

}

/// track_log (navigation).
void bind_track_log(py::module_& m) {
  m.def("track_log", [](const py::object& path, const py::object& calibration, double coil_frequency_hz, double mains_hz,
                        double window_s, const std::optional<Array>& coil_moment_N,
                        const std::optional<Array>& mag_positions_H, double coil_moment_sigma, double mag_position_sigma_m) {
        const std::optional<Calibration> cal = optional_calibration(calibration);
        TrackRunOptions o;
        o.demodulation.coil_frequency_hz = coil_frequency_hz;
        o.demodulation.mains_hz = mains_hz;
        o.window_s = window_s;
        if (coil_moment_N) o.coil_moment_N = vectors_of(*coil_moment_N, "coil_moment_N", 1).front();
        if (mag_positions_H) o.tracking.mag_positions_H = vectors_of(*mag_positions_H, "mag_positions_H", 0);
        o.moment_rel_sigma = coil_moment_sigma, o.mag_position_sigma_m = mag_position_sigma_m;
        const std::string file = path_of(path);
        TrackRun run;
        {
          py::gil_scoped_release nogil;
          run = track_log(file, cal ? &*cal : nullptr, o);
        }
        return tracking_dict(run); },
        py::arg("path"), py::arg("calibration") = py::none(), py::kw_only(),
        py::arg("coil_frequency_hz") = DemodulationOptions{}.coil_frequency_hz, py::arg("mains_hz") = DemodulationOptions{}.mains_hz,
        py::arg("window_s") = 0.0, py::arg("coil_moment_N") = py::none(), py::arg("mag_positions_H") = py::none(),
        py::arg("coil_moment_sigma") = 0.0, py::arg("mag_position_sigma_m") = 0.0,
        R"doc(Locates the coil for every epoch of a raw tracking log (formats.md, "Tracking log").

Each epoch is demodulated (level, drift, the coil's square wave, mains; synchronous with a
coil_state column, else frequency and phase estimated near coil_frequency_hz), and located by
the dipole fit weighted by the coil fields' covariance. Returns the dict of track() (epoch,
position_N, covariance_N, sigma_N, range_m, residual_nT, the unit's angles, the horizontal 95 %
ellipse, snr, quality) with coil_frequency_hz and samples per epoch.)doc");

}

/// read_log (io), dipole_field (navigation).
void bind_tracking(py::module_& m) {
  bind_track(m);
  bind_track_log(m);
  m.def("read_log", [](const py::object& path) {
        const SensorLog log = read_sensor_log(path_of(path));
        std::vector<std::vector<Eigen::Vector3d>> earth, coil;
        std::vector<Eigen::Vector3d> moment;
        py::dict ids;
        std::vector<std::vector<std::string>> id_columns(log.id_names.size());
        for (const auto& r : log.rows) {
          earth.push_back(r.readings), coil.push_back(r.coil);
          moment.push_back(r.coil_moment_N.value_or(Eigen::Vector3d::Constant(kNaN)));
          for (std::size_t i = 0; i < r.ids.size(); ++i) id_columns[i].push_back(r.ids[i]);
        }
        for (std::size_t i = 0; i < log.id_names.size(); ++i) ids[py::str(log.id_names[i])] = id_columns[i];
        std::vector<std::string> names;
        for (const auto& t : log.triads) names.push_back(t.name);
        py::dict d;
        d["source"] = log.source, d["triads"] = names, d["coils"] = log.coils, d["ids"] = ids;
        d["readings"] = to_array(earth, log.triads.size());
        d["coil"] = to_array(coil, log.coils.size());
        d["coil_moment_N"] = to_array(moment);
        return d; },
        py::arg("path"), R"doc(Reads any recording with acc and magK columns (procedure or tracking, formats.md).

Returns a dict: triads, coils, ids (column name -> list of text), readings (n, triads, 3; mg,
nT), coil (n, coils, 3; nT), coil_moment_N (n, 3; A·m², NaN where absent).)doc");

  m.def("dipole_field", [](const Array& moment, const Array& r) {
        const Eigen::Vector3d b = dipole_field(vectors_of(moment, "moment", 1).front(), vectors_of(r, "r", 1).front());
        return to_array(std::vector<Eigen::Vector3d>{b}).reshape({py::ssize_t{3}}); },
        py::arg("moment"), py::arg("r"),
        "Field (nT) of a dipole of moment `moment` (A·m²) at offset `r` (m): 100 (3 (m·r̂) r̂ − m) / |r|³.");
}

/// Survey stations from a path or an array (n, 3): md, inclination_deg, azimuth_true_deg.
std::vector<BoreStation> bore_stations_of(const py::object& stations, const SiteReference& ref, StationUnits& units,
                                          const char* what) {
  if (py::isinstance<py::str>(stations) || py::hasattr(stations, "__fspath__"))
    return read_bore_stations(path_of(stations), ref, &units);
  const Array a = stations.cast<Array>();
  py::buffer_info b = a.request();
  if (b.ndim != 2 || b.shape[1] != 3)
    throw ArgumentError(std::string(what) + ": expected a path or an array (n, 3): md, inclination_deg, azimuth_true_deg");
  const double* p = static_cast<const double*>(b.ptr);
  std::string csv = "md,inclination_deg,azimuth_true_deg\n";
  for (py::ssize_t i = 0; i < b.shape[0]; ++i, p += 3) csv += fmt_g(p[0]) + "," + fmt_g(p[1]) + "," + fmt_g(p[2]) + "\n";
  return parse_bore_stations(csv, std::string("<") + what + " array>", ref, &units);  // the same checks as a file's
}

/// A tie-on from None or six numbers MD, INC, AZ, NORTH, EAST, TVD.
std::optional<TieOn> tie_on_of(const py::object& t, const StationUnits& units, const char* what) {
  if (t.is_none()) return std::nullopt;
  return tie_on_from(t.cast<std::vector<double>>(), units, what);
}

/// path (bore path and its uncertainty).
/// path()'s result: per station md, position, covariance, ellipse (the fused ones with fixes,
/// the survey's beside them), the sources, the plan's deviations, the fixes' verdicts.
py::dict path_dict(const std::vector<BoreStation>& st, const BorePath& bp, const std::vector<PathFix>& fixes) {
  const PathUncertainty& u = bp.survey;
  std::vector<double> md, major, minor, az, tvd;
  for (std::size_t k = 0; k < st.size(); ++k) {
    const HorizontalEllipse e = horizontal_ellipse_95(bp.covariance_N()[k]);
    md.push_back(st[k].md_m), tvd.push_back(bp.position_N()[k].z());
    major.push_back(e.major_m), minor.push_back(e.minor_m), az.push_back(e.azimuth_deg);
  }
  py::dict sources;
  for (std::size_t i = 0; i < u.sources.size(); ++i) sources[py::str(u.sources[i])] = to_array(u.source_covariance[i]);
  py::dict d;
  d["md_m"] = to_array(md), d["position_N"] = to_array(bp.position_N()), d["tvd_m"] = to_array(tvd);
  d["covariance_N"] = to_array(bp.covariance_N()), d["sources"] = sources;
  d["ellipse_major_m"] = to_array(major), d["ellipse_minor_m"] = to_array(minor), d["ellipse_azimuth_deg"] = to_array(az);
  if (!bp.deviations.empty()) {
    std::vector<double> high, right, along, s_high, s_right, plan_md;
    for (const auto& dv : bp.deviations) {
      high.push_back(dv.high_m), right.push_back(dv.right_m), along.push_back(dv.along_m);
      s_high.push_back(dv.sigma_high_m), s_right.push_back(dv.sigma_right_m), plan_md.push_back(dv.plan_md_m);
    }
    d["plan_position_N"] = to_array(bp.plan_N);
    d["plan_md_m"] = to_array(plan_md), d["high_m"] = to_array(high), d["right_m"] = to_array(right);
    d["along_m"] = to_array(along), d["sigma_high_m"] = to_array(s_high), d["sigma_right_m"] = to_array(s_right);
  }
  if (bp.fused) {
    d["survey_position_N"] = to_array(u.position_N), d["survey_covariance_N"] = to_array(u.covariance_N);
    std::vector<double> fmd, normalised;
    py::list used;
    for (std::size_t f = 0; f < fixes.size(); ++f) {
      fmd.push_back(fixes[f].md_m), normalised.push_back(bp.fused->fixes[f].normalised);
      used.append(py::bool_(bp.fused->fixes[f].used));
    }
    py::dict fx;
    fx["md_m"] = to_array(fmd), fx["normalised_residual"] = to_array(normalised), fx["used"] = used;
    d["fixes"] = fx;
  }
  return d;
}

void bind_path(py::module_& m) {
  m.def("path", [](const py::object& stations, const py::object& model, const py::object& reference,
                   const py::object& calibration, const py::object& plan, const py::object& tie_on,
                   const py::object& plan_tie_on, const py::object& fixes) {
        // The site: a dict of the reference JSON's keys, or a path to one.
        const SiteReference ref = py::isinstance<py::dict>(reference)
            ? parse_site_reference(py::module_::import("json").attr("dumps")(reference).cast<std::string>(), "<reference dict>")
            : read_site_reference(path_of(reference));
        StationUnits units, plan_units;
        const std::vector<BoreStation> st = bore_stations_of(stations, ref, units, "stations");
        std::vector<BoreStation> pl;
        if (!plan.is_none()) pl = bore_stations_of(plan, ref, plan_units, "plan");
        ErrorModel em = model.is_none() ? builtin_rev5_model() : read_error_model(path_of(model));
        if (!calibration.is_none()) em = tool_error_model(calibration_of(calibration), em).model;
        BorePathOptions o;
        o.uncertainty = options_for(em);
        o.tie_on = tie_on_of(tie_on, units, "tie_on");
        o.plan_tie_on = tie_on_of(plan_tie_on, plan_units, "plan_tie_on");
        std::vector<PathFix> fx;
        if (!fixes.is_none()) fx = read_path_fixes(path_of(fixes), units);
        BorePath bp;
        {
          py::gil_scoped_release nogil;
          bp = compute_bore_path(st, em, ref, o, pl, fx);
        }
        return path_dict(st, bp, fx); },
        py::arg("stations"), py::arg("model") = py::none(), py::arg("reference") = py::none(), py::kw_only(),
        py::arg("calibration") = py::none(), py::arg("plan") = py::none(), py::arg("tie_on") = py::none(),
        py::arg("plan_tie_on") = py::none(), py::arg("fixes") = py::none(),
        R"doc(The bore path by minimum curvature and its covariance from an ISCWSA-style error model.

stations: a path (md,inclination_deg,azimuth_true_deg, or a survey result with md_m) or an
array (n, 3) of md (the reference's depth units), inclination and true azimuth (deg).
model: a path to an OWSG model table; None = the ISCWSA MWD Rev5 model built in.
reference: the site's reference data, a dict of the reference JSON's keys or a path.
calibration: a calibration (dict or path): the model's sensor terms become the unit's own.
plan: the designed path, as stations; each station's deviation from it.
tie_on: where the path starts, (MD, INC, AZ, NORTH, EAST, TVD): md, inclination and azimuth
as a row of the stations reads, the position in m; None = the first station at (0, 0, 0).
plan_tie_on: where the plan starts, likewise; None = the plan tied to the survey's start.
Returns a dict: md_m, position_N (n, 3; m: north, east, TVD in the tie-on's frame), tvd_m,
covariance_N (n, 3, 3; m²), sources (code -> (n, 3, 3)), and the horizontal 95 % ellipse per
station (ellipse_major_m, ellipse_minor_m, ellipse_azimuth_deg); with a plan also
plan_position_N, plan_md_m, high_m, right_m, along_m, sigma_high_m, sigma_right_m.
fixes: a path to coil fixes (FIXES.csv, fusion.md): position_N, covariance_N, tvd_m, the
ellipses and the plan's deviations are then those of the path conditioned on them; the
survey-only path is in survey_position_N, survey_covariance_N, and the fixes' verdicts in
fixes (md_m, normalised_residual, used).)doc");
}

/// reference (the site's field from the WMM2025).
void bind_reference(py::module_& m) {
  m.def("reference", [](double latitude_deg, double longitude_deg, double height_m, const std::string& date,
                        bool extrapolate) {
        double year = 0;
        try {
          year = parse_iso_date(date).decimal_year();
        } catch (const ArgumentError& e) {
          throw ArgumentError(std::string("date: ") + e.what());
        }
        const GeomagneticModel& model = GeomagneticModel::wmm2025();
        const GeodeticSite site{latitude_deg, longitude_deg, height_m};
        const SiteReference r = site_reference(model, site, year, extrapolate);
        const FieldElements f = model.field(site, year, extrapolate);
        py::dict out = py::module_::import("json").attr("loads")(
            site_reference_to_json(r, {model.name(), date, year, longitude_deg, height_m}));
        out["north_nT"] = f.north_nT, out["east_nT"] = f.east_nT, out["down_nT"] = f.down_nT;
        out["horizontal_nT"] = f.horizontal_nT;
        return out; },
        py::arg("latitude_deg"), py::arg("longitude_deg"), py::arg("height_m"), py::arg("date"), py::kw_only(),
        py::arg("extrapolate") = false,
        R"doc(The site's reference field from the World Magnetic Model 2025 (compiled in).

latitude_deg, longitude_deg: WGS84 geodetic (deg, east positive); height_m above the
ellipsoid; date: YYYY-MM-DD within 2025–2030 (else ArgumentError unless extrapolate).
Returns a dict with the keys of path's REFERENCE.json ("Btotal (nT)", "Dip (deg)",
"Declination (deg)", "G (m/s2)", their "... sigma" from the WMM2025 error model, "Model",
"Date", "Decimal year"), accepted as path()'s reference, and the field's north_nT, east_nT,
down_nT, horizontal_nT.)doc");
}

}  // namespace

PYBIND11_MODULE(_hddcal, m) {
  m.doc() = "hddcal: misalignment calibration and navigation of HDD sensor units (native module).";
  // Like the CLI: Ceres' glog lines off the interpreter's stderr (the library sets no log state).
  FLAGS_minloglevel = google::GLOG_FATAL;
  FLAGS_stderrthreshold = google::GLOG_FATAL;
  register_errors(m);
  bind_recordings(m);
  bind_calibration(m);
  bind_calibration_io(m);
  bind_simulation(m);
  bind_survey(m);
  bind_tracking(m);
  bind_path(m);
  bind_reference(m);
}
