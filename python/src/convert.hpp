// The native module's conversions at the edge: numpy arrays to the library's vectors and back,
// paths, calibrations as dicts or files, recordings from arrays. Shared by the binding files of
// every domain (python/src/*.cpp); header-only, as each is a few lines.
#pragma once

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
#include "hddcal/output/survey_report.hpp"
#include "hddcal/output/tracking_report.hpp"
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

namespace hddcal::python {

namespace py = pybind11;

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- arrays ---------------------------------------------------------------------------------

/// An (n, k, 3) array as n rows of k vectors; a (k, 3) array is one row. Throws ArgumentError.
inline std::vector<std::vector<Eigen::Vector3d>> rows_of_vectors(const Array& a, const char* what, std::size_t k) {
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
inline std::vector<Eigen::Vector3d> vectors_of(const Array& a, const char* what, std::size_t n) {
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

inline Array to_array(const std::vector<std::vector<Eigen::Vector3d>>& rows, std::size_t k) {
  Array a({static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(k), py::ssize_t{3}});
  double* p = a.mutable_data();
  for (const auto& r : rows)
    for (const auto& v : r) *p++ = v[0], *p++ = v[1], *p++ = v[2];
  return a;
}

inline Array to_array(const std::vector<Eigen::Vector3d>& v) {
  Array a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  double* p = a.mutable_data();
  for (const auto& x : v) *p++ = x[0], *p++ = x[1], *p++ = x[2];
  return a;
}

/// A (3, 3) matrix per item: an array (n, 3, 3).
inline Array to_array(const std::vector<Eigen::Matrix3d>& v) {
  Array a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}, py::ssize_t{3}});
  double* p = a.mutable_data();
  for (const auto& c : v)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) *p++ = c(i, j);
  return a;
}

inline Array to_array(const std::vector<double>& v) {
  Array a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

// ---- calibrations as dicts ------------------------------------------------------------------

/// A str or os.PathLike as a path string (os.fspath).
inline std::string path_of(const py::object& p) {
  return py::str(py::module_::import("os").attr("fspath")(p)).cast<std::string>();
}

/// A number as text that reads back to the same double.
inline std::string fmt_g(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

inline py::object json_loads(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

/// A calibration from a dict (the JSON of formats.md) or a path to a calibration file.
inline Calibration calibration_of(const py::object& c) {
  if (py::isinstance<py::str>(c) || py::hasattr(c, "__fspath__"))
    return read_calibration(path_of(c));
  if (!py::isinstance<py::dict>(c)) throw ArgumentError("calibration: expected a dict (hddcal.calibration.v1) or a path");
  const std::string text = py::module_::import("json").attr("dumps")(c).cast<std::string>();
  return calibration_from_json(text, "<calibration dict>");
}

inline std::optional<Calibration> optional_calibration(const py::object& c) {
  if (c.is_none()) return std::nullopt;
  return calibration_of(c);
}

/// The unit's triads by name: given, else those of the calibration, else acc, mag1..magN.
inline std::vector<Triad> triads_of(const std::optional<std::vector<std::string>>& names, const Calibration* cal,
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

inline std::size_t triads_in(const Array& a) {
  const auto b = a.request();
  if (b.ndim == 3) return static_cast<std::size_t>(b.shape[1]);
  if (b.ndim == 2) return static_cast<std::size_t>(b.shape[0]);
  throw ArgumentError("readings: expected an array of shape (n, triads, 3)");
}

inline StepKind rotation_of(const std::string& s) {
  if (const auto kind = step_kind_from_string(s)) return *kind;
  throw ArgumentError("rotation: '" + s + "' is not roll, azimuth or static");
}

// ---- Recording ------------------------------------------------------------------------------

inline Recording make_recording(const std::vector<std::string>& triads, const std::vector<std::string>& rotation,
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

// The bindings of each domain, one file each (one .cpp per domain beside this header).
void register_errors(py::module_& m);
void bind_recordings(py::module_& m);
void bind_calibration(py::module_& m);
void bind_calibration_io(py::module_& m);
void bind_simulation(py::module_& m);
void bind_survey(py::module_& m);
void bind_tracking(py::module_& m);
void bind_path(py::module_& m);
void bind_reference(py::module_& m);
void bind_job(py::module_& m);
void bind_intersect(py::module_& m);
void bind_records(py::module_& m);

/// path()'s result dict of a bore path (path.cpp), shared with job().
py::dict path_dict(const std::vector<BoreStation>& stations, const BorePath& path, const std::vector<PathFix>& fixes);

}  // namespace hddcal::python
