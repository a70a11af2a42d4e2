// A unit's calibration history for Python: hddcal.records(path) opens the SQLite records
// (docs/records.md) as calibrate --records and `hddcal records` do.
#include "convert.hpp"
#include "hddcal/io/calibration_json.hpp"
#include "hddcal/output/records_report.hpp"
#include "hddcal/records/calibration_records.hpp"

namespace hddcal::python {
namespace {

py::dict record_dict(const CalibrationRecord& r) {
  py::dict d;
  d["id"] = r.id, d["unit"] = r.unit, d["date"] = r.date, d["procedure_sha256"] = r.procedure_sha256;
  d["temperature_c"] = r.temperature_c ? py::object(py::float_(*r.temperature_c)) : py::object(py::none());
  d["method"] = r.method, d["flags"] = r.flags, d["source"] = r.source;
  d["model"] = r.model, d["roll_reference"] = r.roll_reference;
  return d;
}

}  // namespace

void bind_records(py::module_& m) {
  py::class_<CalibrationRecords>(m, "Records", R"doc(A unit's calibration records (SQLite; docs/records.md).)doc")
      .def(py::init([](const py::object& path, bool create) { return std::make_unique<CalibrationRecords>(path_of(path), create); }),
           py::arg("path"), py::kw_only(), py::arg("create") = true)
      .def("store", [](CalibrationRecords& r, const py::object& calibration, const std::string& unit, const py::object& procedure,
                       const std::optional<std::string>& date) {
             StoreRequest q;
             q.unit = unit, q.date = date.value_or(today_utc());
             q.procedure_sha256 = file_sha256(path_of(procedure));
             q.source = std::filesystem::path(path_of(procedure)).filename().string();
             const Calibration c = calibration_of(calibration);
             py::gil_scoped_release nogil;
             return r.store(c, q); },
           py::arg("calibration"), py::kw_only(), py::arg("unit"), py::arg("procedure"), py::arg("date") = py::none(),
           R"doc(Stores a calibration (a dict as calibrate() returns, or a JSON path) of `unit`, made from the
procedure recording at `procedure` (its SHA-256 is stored), on `date` (YYYY-MM-DD, default today,
UTC). Returns the record's id.)doc")
      .def("list", [](const CalibrationRecords& r, const std::string& unit) {
             py::list out;
             for (const auto& x : r.list(unit)) out.append(record_dict(x));
             return out; },
           py::arg("unit") = "", R"doc(The records (of one unit, or all), in the order stored, as dicts.)doc")
      .def("diff", [](const CalibrationRecords& r, const std::string& unit, const std::optional<std::string>& from_date,
                      const std::optional<std::string>& to_date, double false_alarm) {
             DiffOptions o;
             o.from_date = from_date, o.to_date = to_date, o.false_alarm = false_alarm;
             return json_loads(records_diff_json(unit, r.diff(unit, o))); },
           py::arg("unit"), py::kw_only(), py::arg("from_date") = py::none(), py::arg("to_date") = py::none(),
           py::arg("false_alarm") = DiffOptions{}.false_alarm,
           R"doc(A unit's consecutive calibrations compared, as `hddcal records DB diff --json` prints it:
{"unit", "pairs": [{"from", "to", "significant": [{"parameter", "change", "sigma", "unit", "z"}], "z_bound"}]}.)doc")
      .def("parameters", [](const CalibrationRecords& r, std::int64_t id) {
             py::list out;
             for (const auto& p : r.parameters(id)) {
               py::dict d;
               d["name"] = p.name, d["value"] = p.value, d["sigma"] = p.sigma, d["unit"] = p.unit;
               out.append(d);
             }
             return out; },
           py::arg("id"), R"doc(A record's parameters: name, value, sigma, unit (deg, mg, nT, or "" for a scale entry).)doc");
  m.def("records", [](const py::object& path, bool create) { return std::make_unique<CalibrationRecords>(path_of(path), create); },
        py::arg("path"), py::kw_only(), py::arg("create") = true,
        R"doc(Opens (creates, unless create=False) a unit's calibration records: a Records.)doc");
}

}  // namespace hddcal::python
