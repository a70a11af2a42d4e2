// hddcal reference --site LAT,LON,HEIGHT_M --date YYYY-MM-DD -o REFERENCE.json [--extrapolate]
#include <fmt/format.h>

#include "commands.hpp"
#include "format.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/site_reference_json.hpp"
#include "hddcal/navigation/survey/geomagnetic_model.hpp"
#include "site_option.hpp"

namespace hddcal::cli {

Action add_reference(CLI::App& app) {
  struct Args {
    std::string output;
    SiteArgs site;
  };
  auto a = std::make_shared<Args>();
  app.add_option("-o,--output", a->output, "the site's reference (JSON, path's REFERENCE.json layout)")->required();
  add_site_options(app, a->site, true);
  return [a]() {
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
