// Python bindings: the site's reference field from the WMM2025.
#include "convert.hpp"

namespace hddcal::python {

namespace {

/// reference (the site's field from the WMM2025).

}  // namespace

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

}  // namespace hddcal::python
