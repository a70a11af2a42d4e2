// Python bindings: recordings from arrays and files, and back.
#include "convert.hpp"

namespace hddcal::python {

namespace {

/// The Recording class and the procedure reader and writer (core, io).

}  // namespace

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

}  // namespace hddcal::python
