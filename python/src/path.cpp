// Python bindings: the bore path with its ellipses, conditioned on coil fixes; two bores meeting.
#include "convert.hpp"
#include "hddcal/navigation/borepath/separation.hpp"
#include "hddcal/io/as_built_csv.hpp"
#include "hddcal/io/path_csv.hpp"
#include "hddcal/io/atomic_output.hpp"
#include "hddcal/navigation/borepath/intersect.hpp"
#include "hddcal/simulation/intersect_simulation.hpp"

namespace hddcal::python {

namespace {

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

}  // namespace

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
  // Per source where the path kept them (a job keeps none: PathUncertaintyOptions::per_source).
  for (std::size_t i = 0; i < u.sources.size() && i < u.source_covariance.size(); ++i)
    sources[py::str(u.sources[i])] = to_array(u.source_covariance[i]);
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

namespace {

/// The site's reference: a dict of the reference JSON's keys, or a path to one.
SiteReference reference_of(const py::object& reference) {
  return py::isinstance<py::dict>(reference)
             ? parse_site_reference(py::module_::import("json").attr("dumps")(reference).cast<std::string>(),
                                    "<reference dict>")
             : read_site_reference(path_of(reference));
}

/// intersect()'s meeting: MEETING.json's quantities as arrays.
py::dict meeting_dict(const Meeting& m) {
  py::dict d;
  d["a_end_N"] = to_array(std::vector<Eigen::Vector3d>{m.a_end_N}).attr("reshape")(3);
  d["b_end_N"] = to_array(std::vector<Eigen::Vector3d>{m.b_end_N}).attr("reshape")(3);
  d["b_minus_a"] = to_array(std::vector<Eigen::Vector3d>{m.b_minus_a}).attr("reshape")(3);
  d["covariance"] = to_array(std::vector<Eigen::Matrix3d>{m.covariance}).attr("reshape")(3, 3);
  d["b_minus_a_survey_only"] = to_array(std::vector<Eigen::Vector3d>{m.b_minus_a_survey}).attr("reshape")(3);
  d["covariance_survey_only"] = to_array(std::vector<Eigen::Matrix3d>{m.covariance_survey}).attr("reshape")(3, 3);
  d["ahead_m"] = m.ahead_m, d["right_m"] = m.right_m, d["up_m"] = m.up_m;
  d["steer_inclination_deg"] = m.steer_inclination_deg, d["steer_azimuth_deg"] = m.steer_azimuth_deg;
  d["dogleg_deg_per_30m"] = m.dogleg_deg_per_30m;
  return d;
}

/// intersect(): the bores read, conditioned on the ranging fixes, as dicts.
/// Two wells' stations and models at one site (the second's model the first's where None).
struct TwoWells {
  SiteReference ref;
  StationUnits ua, ub;
  std::vector<BoreStation> a, b;
  ErrorModel ma, mb;
};
TwoWells two_wells_of(const py::object& stations_a, const py::object& stations_b, const py::object& model,
                      const py::object& reference, const py::object& model_b, const char* name_a, const char* name_b) {
  TwoWells t;
  t.ref = reference_of(reference);
  t.a = bore_stations_of(stations_a, t.ref, t.ua, name_a);
  t.b = bore_stations_of(stations_b, t.ref, t.ub, name_b);
  t.ma = model.is_none() ? builtin_rev5_model() : load_error_model(path_of(model));
  t.mb = model_b.is_none() ? t.ma : load_error_model(path_of(model_b));
  return t;
}

py::dict intersect_dict(const py::object& stations_a, const py::object& stations_b, const py::object& model,
                        const py::object& reference, const py::object& model_b, const std::vector<double>& tie_on_a,
                        const std::vector<double>& tie_on_b, const py::object& ranging) {
  const TwoWells t = two_wells_of(stations_a, stations_b, model, reference, model_b, "stations_a", "stations_b");
  const SiteReference& ref = t.ref;
  const StationUnits &ua = t.ua, &ub = t.ub;
  const std::vector<BoreStation> &a = t.a, &b = t.b;
  const ErrorModel &ma = t.ma, &mb = t.mb;
  IntersectOptions o;
  o.uncertainty_a = options_for(ma), o.uncertainty_b = options_for(mb);
  o.tie_on_a = tie_on_from(tie_on_a, ua, "tie_on_a");
  o.tie_on_b = tie_on_from(tie_on_b, ub, "tie_on_b");
  const std::vector<RangingFix> fixes = read_ranging_fixes(path_of(ranging), ua, ub);
  Intersection r;
  {
    py::gil_scoped_release nogil;
    r = intersect_bores(a, ma, b, mb, ref, o, fixes);
  }
  py::dict d;
  d["a"] = path_dict(a, r.a, {}), d["b"] = path_dict(b, r.b, {});
  d["meeting"] = meeting_dict(r.meeting);
  std::vector<double> md_a, normalised;
  py::list used;
  for (std::size_t f = 0; f < fixes.size(); ++f) {
    md_a.push_back(fixes[f].md_a), normalised.push_back(r.fixes[f].normalised);
    used.append(py::bool_(r.fixes[f].used));
  }
  py::dict fx;
  fx["md_a"] = to_array(md_a), fx["normalised_residual"] = to_array(normalised), fx["used"] = used;
  d["fixes"] = fx;
  return d;
}

py::dict separation_dict(const py::object& reference_stations, const py::object& offset_stations, const py::object& model,
                         const py::object& reference, const py::object& model_offset, const std::vector<double>& tie_on,
                         const std::vector<double>& tie_on_offset, const std::optional<double>& kick_off, double radius_m,
                         double radius_offset_m, double k, double surface_margin_m, double sigma_pa_m,
                         const std::optional<std::vector<double>>& levels, const py::dict& offset_paths,
                         const py::dict& as_built, const std::optional<double>& as_built_sigma_m) {
  const TwoWells t = two_wells_of(reference_stations, offset_stations, model, reference, model_offset, "reference_stations",
                                  "offset_stations");
  const SiteReference& ref = t.ref;
  const StationUnits &ur = t.ua, &uo = t.ub;
  const std::vector<BoreStation> &r = t.a, &o = t.b;
  const ErrorModel &mr = t.ma, &mo = t.mb;
  SeparationOptions so;
  so.radius_reference_m = radius_m, so.radius_offset_m = radius_offset_m, so.k = k;
  so.surface_margin_m = surface_margin_m, so.sigma_pa_m = sigma_pa_m;
  if (levels) {
    if (levels->size() != 2) throw ArgumentError("separation: levels as (stop, caution)");
    so.stop_below = (*levels)[0], so.caution_below = (*levels)[1];
  }
  std::optional<double> kick;
  if (kick_off) kick = *kick_off * ur.depth_to_m;
  // The offsets: the offset well's stations (where given), each written path, each as-built line.
  std::vector<std::pair<std::string, std::vector<SeparationRow>>> rows;
  std::vector<std::pair<std::string, WrittenPath>> written;
  for (const auto& [name, file] : offset_paths)
    written.emplace_back(name.cast<std::string>(), read_path_csv(path_of(py::reinterpret_borrow<py::object>(file)), ref.depth_to_m()));
  std::vector<AsBuiltLine> lines;
  for (const auto& [name, file] : as_built) {
    lines.push_back(read_as_built(path_of(py::reinterpret_borrow<py::object>(file)), as_built_sigma_m));
    lines.back().name = name.cast<std::string>();
  }
  {
    py::gil_scoped_release nogil;
    const TieOn tie = tie_on_from(tie_on, ur, "tie_on");
    if (!o.empty())
      rows.emplace_back("offset", separate_wells(r, mr, tie, o, mo, tie_on_from(tie_on_offset, uo, "tie_on_offset"), ref, kick, so).rows);
    for (const auto& [name, p] : written) rows.emplace_back(name, separate_from_path(r, mr, tie, ref, p, so).rows);
    for (const auto& l : lines) rows.emplace_back(l.name, separate_from_line(r, mr, tie, ref, l, so).rows);
  }
  std::vector<double> md, off, dist, clear, sig, sf, clock;
  std::vector<std::string> kind, level, direction, offset;
  for (const auto& [name, list] : rows)
    for (const SeparationRow& x : list) {
      offset.push_back(name);
      md.push_back(x.md_m), off.push_back(x.offset_md_m), dist.push_back(x.distance_m), clear.push_back(x.clearance_m);
      sig.push_back(x.sigma_s_m), sf.push_back(x.separation_factor), clock.push_back(x.highside_deg);
      kind.push_back(x.kind == SeparationRow::Kind::Station ? "station" : "minimum");
      level.push_back(to_string(x.level)), direction.push_back(x.direction);
    }
  py::dict d;
  d["offset"] = offset;
  d["kind"] = kind, d["md_m"] = to_array(md), d["offset_md_m"] = to_array(off), d["distance_m"] = to_array(dist);
  d["clearance_m"] = to_array(clear), d["sigma_s_m"] = to_array(sig), d["separation_factor"] = to_array(sf);
  d["level"] = level, d["highside_deg"] = to_array(clock), d["offset_direction"] = direction;
  return d;
}

}  // namespace

void bind_intersect(py::module_& m) {
  m.def("separation", &separation_dict, py::arg("reference_stations"), py::arg("offset_stations"), py::arg("model") = py::none(),
        py::arg("reference") = py::none(), py::kw_only(), py::arg("model_offset") = py::none(), py::arg("tie_on"),
        py::arg("tie_on_offset"), py::arg("kick_off") = py::none(), py::arg("radius_m") = 0.0,
        py::arg("radius_offset_m") = 0.0, py::arg("k") = SeparationOptions{}.k,
        py::arg("surface_margin_m") = SeparationOptions{}.surface_margin_m, py::arg("sigma_pa_m") = SeparationOptions{}.sigma_pa_m,
        py::arg("levels") = py::none(), py::arg("offset_paths") = py::dict(), py::arg("as_built") = py::dict(),
        py::arg("as_built_sigma_m") = py::none(),
        R"doc(ISCWSA's separation factor of a well against another at every reference station, the same
call as `hddcal separation` (docs/intersect.md): stations as path() takes them, each well's
tie-on (MD, INC, AZ, NORTH, EAST, TVD) in one frame, model (model_offset) the OWSG error models
(None: ISCWSA MWD Rev5), kick_off the reference's md (its units) where the offset is a sidetrack
of it. Returns, per reference station and per local minimum of the SF between them (kind
"station" or "minimum"), md_m, offset_md_m, distance_m, clearance_m, sigma_s_m,
separation_factor, level ("stop", "caution", "clear": levels=(stop, caution) the SF below which each
applies, default (1.0, 1.5)), highside_deg and offset_direction, and per row its offset's name
("offset" for offset_stations). offset_paths {name: PATH.csv} adds paths hddcal wrote (fused
ones too), as_built {name: AS_BUILT.csv} as-built lines (as_built_sigma_m for a file without σ).)doc");

  m.def("intersect", &intersect_dict,
        py::arg("stations_a"), py::arg("stations_b"), py::arg("model") = py::none(), py::arg("reference") = py::none(),
        py::kw_only(), py::arg("model_b") = py::none(), py::arg("tie_on_a"), py::arg("tie_on_b"), py::arg("ranging"),
        R"doc(Two drill heads meeting (docs/intersect.md), the same call as `hddcal intersect`: both
bores conditioned on A's ranging fixes of B's coil at once, over both bores' error terms (global
terms shared, the others per bore).

stations_a, stations_b: each bore's stations, as path() takes them; model (model_b): the OWSG
error model(s), None = ISCWSA MWD Rev5; reference: the site's reference (dict or path);
tie_on_a, tie_on_b: (MD, INC, AZ, NORTH, EAST, TVD) of each bore's entry in one frame;
ranging: the path of RANGING.csv.
Returns a dict: a and b (path()'s dicts of each bore, fused, with survey_position_N), meeting
(a_end_N, b_end_N, b_minus_a with covariance, b_minus_a_survey_only with covariance_survey_only,
ahead_m, right_m, up_m, steer_inclination_deg, steer_azimuth_deg, dogleg_deg_per_30m) and fixes
(md_a, normalised_residual, used).)doc");

  m.def("simulate_intersect", [](const std::string& prefix, std::uint64_t seed, double length_m, double gap_m, bool raw) {
        IntersectSimSpec s;
        s.crossing.bore.seed = seed;
        s.crossing.bore.length_m = length_m;
        s.gap_m = gap_m;
        s.raw = raw;
        const SimulatedIntersect x = simulate_intersect(s);
        std::vector<std::pair<std::filesystem::path, std::string>> files;
        for (auto& [name, text] : intersect_files(x, prefix)) files.emplace_back(name, std::move(text));
        write_files_atomic(files);
        const auto tie = [](const TieOn& t) {
          return std::vector<double>{t.station.md_m, rad2deg(t.station.inclination_rad), rad2deg(t.station.azimuth_rad),
                                     t.position_N.x(), t.position_N.y(), t.position_N.z()};
        };
        py::dict d;
        d["tie_on_a"] = tie(x.tie_on_a), d["tie_on_b"] = tie(x.tie_on_b);
        d["b_minus_a_true"] = to_array(std::vector<Eigen::Vector3d>{x.b_minus_a_true}).attr("reshape")(3);
        return d; },
        py::arg("prefix"), py::kw_only(), py::arg("seed") = 1, py::arg("length_m") = 1000.0, py::arg("gap_m") = 10.0,
        py::arg("raw") = false,
        R"doc(Writes a simulated intersect (`hddcal simulate --intersect PREFIX`): PREFIX.a.stations.csv,
.b.stations.csv, .ranging.csv, .model.csv, .reference.json, .truth.json; with raw also
.unit.procedure.csv and per ranging station .ranging-NN.tracklog.csv. Returns tie_on_a,
tie_on_b (as intersect() takes them) and b_minus_a_true (m).)doc");
}

void bind_path(py::module_& m) {
  m.def("path", [](const py::object& stations, const py::object& model, const py::object& reference,
                   const py::object& calibration, const py::object& plan, const py::object& tie_on,
                   const py::object& plan_tie_on, const py::object& fixes) {
        const SiteReference ref = reference_of(reference);
        StationUnits units, plan_units;
        const std::vector<BoreStation> st = bore_stations_of(stations, ref, units, "stations");
        std::vector<BoreStation> pl;
        if (!plan.is_none()) pl = bore_stations_of(plan, ref, plan_units, "plan");
        ErrorModel em = model.is_none() ? builtin_rev5_model() : load_error_model(path_of(model));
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

}  // namespace hddcal::python
