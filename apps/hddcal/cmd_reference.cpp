// hddcal reference --site LAT,LON,HEIGHT_M --date YYYY-MM-DD -o REFERENCE.json [--extrapolate]
// hddcal reference --shots SHOTS.csv --calibration CALIBRATION.json --line-azimuth DEG[,SIGMA_DEG]
//                  [--housing-sigma DEG] [--site LAT,LON,H --date D] -o REFERENCE.json
#include <fmt/format.h>

#include "commands.hpp"
#include "format.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/io/site_reference_json.hpp"
#include "hddcal/navigation/survey/geomagnetic_model.hpp"
#include "hddcal/navigation/survey/reference_shots.hpp"
#include "site_option.hpp"

namespace hddcal::cli {
namespace {

struct ReferenceArgs {
  std::string output, shots, calibration;
  std::vector<double> line;  ///< azimuth (deg), and its σ (deg) where given
  double housing_sigma = ReferenceShotsOptions{}.housing_sigma_deg;
  SiteArgs site;
};

void print_reference(const char* what, const SiteReference& r) {
  fmt::print("{}: total {:.1f} ± {:.1f} nT, dip {:.3f} ± {:.3f}°, declination {:.3f} ± {:.3f}°\n", what, r.field_nT,
             r.field_sigma_nT.value_or(0.0), rad2deg(r.dip_rad), rad2deg(r.dip_sigma_rad.value_or(0.0)),
             rad2deg(r.declination_rad), rad2deg(r.declination_sigma_rad.value_or(0.0)));
}

/// `reference --shots`: the site's own field from the calibrated unit's shots on a staked line.
int run_shots(const ReferenceArgs& a) {
  if (a.calibration.empty()) throw ArgumentError("--shots needs --calibration (the unit's calibration)");
  if (a.line.empty() || a.line.size() > 2) throw ArgumentError("--shots needs --line-azimuth DEG[,SIGMA_DEG] (the line's true azimuth)");
  check_outputs({a.shots, a.calibration}, {a.output});
  ReferenceShotsOptions o;
  o.line_azimuth_deg = a.line[0];
  if (a.line.size() == 2) o.line_azimuth_sigma_deg = a.line[1];
  o.housing_sigma_deg = a.housing_sigma;
  o.validate();
  set_current_input(a.calibration);
  const Calibration cal = read_calibration(a.calibration);
  set_current_input(a.shots);
  const SensorLog log = read_sensor_log(a.shots, cli_read_options());
  const ReferenceShots r = reference_from_shots(log, cal, o);
  std::optional<SiteReference> model;
  ReferenceProvenance p{"reference shots", a.site.date, 0.0, 0.0, 0.0};
  if (a.site.given()) {
    const SiteAt at = site_at(a.site);
    model = site_reference(GeomagneticModel::wmm2025(), at.site, at.decimal_year, a.site.extrapolate);
    p.decimal_year = at.decimal_year, p.longitude_deg = at.site.longitude_deg, p.height_m = at.site.height_m;
  }
  ReferenceShots out = r;
  if (model) out.reference.latitude_rad = model->latitude_rad, out.reference.gravity_m_s2 = model->gravity_m_s2;
  write_outputs({{a.output, reference_shots_to_json(out, o, p, model ? &*model : nullptr)}});
  print_reference(fmt::format("reference shots ({} of {} spots)", r.used, r.spots.size()).c_str(), out.reference);
  for (const ReferenceSpot& s : r.spots)
    if (!s.used) fmt::print("spot {} left out: {}\n", s.name, s.reason);
  if (model) print_reference(GeomagneticModel::wmm2025().name().c_str(), *model);
  return 0;
}

}  // namespace

Action add_reference(CLI::App& app) {
  auto a = std::make_shared<ReferenceArgs>();
  app.add_option("-o,--output", a->output, "the site's reference (JSON, path's REFERENCE.json layout)")->required();
  add_site_options(app, a->site, false);
  const char* g = "Reference shots: the site's own field, measured with the calibrated unit (docs/site-field.md)";
  app.add_option("--shots", a->shots,
                 "the shots (CSV: a survey recording with station = the spot and direction = forward or back along the line)")
      ->group(g);
  app.add_option("--calibration", a->calibration, "--shots: the unit's calibration (JSON)")->group(g);
  app.add_option("--line-azimuth", a->line, "--shots: DEG[,SIGMA_DEG]: the line's true azimuth, forward, and its 1σ (default 0.05°)")
      ->delimiter(',')->group(g);
  app.add_option("--housing-sigma", a->housing_sigma, "--shots: the housing's azimuth on the line, 1σ per shot, deg")
      ->check(CLI::Range(0.0, 10.0))->capture_default_str()->group(g);
  return [a]() {
    if (!a->shots.empty()) return run_shots(*a);
    if (!a->calibration.empty() || !a->line.empty()) throw ArgumentError("--calibration and --line-azimuth go with --shots");
    if (!a->site.given()) throw ArgumentError("give --site and --date (the WMM's reference) or --shots (the site's own)");
    check_outputs({}, {a->output});
    const SiteAt at = site_at(a->site);
    const GeomagneticModel& model = GeomagneticModel::wmm2025();
    const SiteReference r = site_reference(model, at.site, at.decimal_year, a->site.extrapolate);
    ReferenceProvenance p{model.name(), a->site.date, at.decimal_year, at.site.longitude_deg, at.site.height_m};
    write_outputs({{a->output, site_reference_to_json(r, p)}});
    fmt::print("{} at {:.5f}°, {:.5f}°, {:g} m on {} ({:.4f}): total {:.1f} ± {:.0f} nT, dip {:.3f} ± {:.2f}°, "
               "declination {:.3f} ± {:.2f}°, gravity {:.5f} m/s²\n",
               model.name(), at.site.latitude_deg, at.site.longitude_deg, at.site.height_m, a->site.date, at.decimal_year,
               r.field_nT, *r.field_sigma_nT, rad2deg(r.dip_rad), rad2deg(*r.dip_sigma_rad), rad2deg(r.declination_rad),
               rad2deg(*r.declination_sigma_rad), r.gravity_m_s2);
    return 0;
  };
}

}  // namespace hddcal::cli
