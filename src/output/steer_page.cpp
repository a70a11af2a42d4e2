#include "hddcal/output/steer_page.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include <chrono>

#include "hddcal/core/calendar_date.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/output/job_report.hpp"

namespace hddcal {

namespace detail {
extern const unsigned char embedded_steer_html[];
extern const std::size_t embedded_steer_html_size;
}  // namespace detail

namespace {

using json = nlohmann::ordered_json;

double r4(double x) { return std::round(x * 1e4) / 1e4; }

json offset_json(const PlanOffset& o) {
  return {{"md_m", r4(o.md_m)},         {"north_m", r4(o.position_N.x())}, {"east_m", r4(o.position_N.y())},
          {"tvd_m", r4(o.position_N.z())}, {"plan_md_m", r4(o.plan_md_m)}, {"right_m", r4(o.right_m)},
          {"high_m", r4(o.high_m)},     {"band_right_m", r4(o.band_right_m)}, {"band_high_m", r4(o.band_high_m)}};
}

json path_json(const JobResult& r) {
  json st = json::array(), plan = json::array();
  const auto& pos = r.path.position_N();
  for (std::size_t k = 0; k < r.stations.size(); ++k) {
    json s = {{"md_m", r4(r.stations[k].md_m)}, {"north_m", r4(pos[k].x())}, {"east_m", r4(pos[k].y())}, {"tvd_m", r4(pos[k].z())}};
    if (k < r.path.deviations.size()) {
      const PlanDeviation& d = r.path.deviations[k];
      s["right_m"] = r4(d.right_m), s["high_m"] = r4(d.high_m);
      s["band_right_m"] = r4(1.959964 * d.sigma_right_m), s["band_high_m"] = r4(1.959964 * d.sigma_high_m);
    }
    st.push_back(s);
  }
  for (std::size_t k = 0; k < r.path.plan_N.size(); ++k)
    plan.push_back({{"md_m", r4(r.path.plan_stations[k].md_m)}, {"north_m", r4(r.path.plan_N[k].x())},
                    {"east_m", r4(r.path.plan_N[k].y())}, {"tvd_m", r4(r.path.plan_N[k].z())}});
  return {{"stations", st}, {"plan", plan}};
}

json picture_json(const SteerPicture& p) {
  json u = json::array();
  for (const auto& x : p.utilities)
    u.push_back({{"name", x.name}, {"least_sf", r4(x.least_sf)}, {"level", to_string(x.level)}, {"md_m", r4(x.md_m)},
                 {"distance_m", r4(x.distance_m)}, {"direction", x.direction}});
  return {{"md_m", r4(p.md_m)},
          {"has_plan", p.has_plan},
          {"sensor", offset_json(p.sensor)},
          {"bit", offset_json(p.bit)},
          {"ahead", offset_json(p.ahead)},
          {"curvature_deg_per_30m", r4(p.curvature_deg_per_30m)},
          {"steer",
           {{"toolface_deg", r4(p.steer.toolface_deg)}, {"turn", p.steer.turn},
            {"dogleg_deg_per_30m", r4(p.steer.dogleg_deg_per_30m)}, {"length_m", r4(p.steer.length_m)}, {"rods", p.rods}}},
          {"utilities", u}};
}

json result_json(const JobResult& r) {
  json coils = json::array();
  const std::vector<FixVerdict> v = job_fix_verdicts(r);
  for (std::size_t c = 0, k = 0; c < r.coils.size(); ++c) {
    if (!r.coils[c].fix) continue;
    const FixVerdict& f = v[k++];
    coils.push_back({{"md_m", r4(r.coils[c].fix->md_m)}, {"used", f.used},
                     {"normalised_residual", std::isfinite(f.normalised_residual) ? json(r4(f.normalised_residual)) : json(nullptr)},
                     {"reason", f.reason}});
  }
  json qc = {{"stations_recorded", r.survey.stations.size()}, {"stations_passing", r.stations.size()}};
  qc["interference"] = to_string(r.survey.interference.mode);
  if (!r.survey.interference.empty()) qc["axial_sigma_nT"] = r4(r.survey.interference.mean_axial_sigma_nT());
  json ref = {{"field_nT", r4(r.reference.field_nT)}, {"dip_deg", r4(rad2deg(r.reference.dip_rad))},
              {"declination_deg", r4(rad2deg(r.reference.declination_rad))}};
  if (r.reference.declination_sigma_rad) ref["declination_sigma_deg"] = r4(rad2deg(*r.reference.declination_sigma_rad));
  json j = path_json(r);
  j["coils"] = coils, j["qc"] = qc, j["reference"] = ref;
  return j;
}

}  // namespace

std::string steer_state_json(const LiveJob& live) {
  json j;
  j["format"] = "hddcal.steer.v1";
  j["version"] = live.version();
  j["updated_utc"] = live.result() ? json(format_iso_utc(live.updated_utc_s())) : json(nullptr);
  j["compute_ms"] = std::round(live.compute_s() * 1e4) / 10.0;
  j["error"] = live.error().empty() ? json(nullptr) : json(live.error());
  j["error_utc"] = live.error().empty() ? json(nullptr) : json(format_iso_utc(live.error_utc_s()));
  if (live.result()) {
    j["job"] = live.result()->job.name;
    const json r = result_json(*live.result());
    for (const auto& [k, v] : r.items()) j[k] = v;
  }
  if (live.picture()) j["picture"] = picture_json(*live.picture());
  return j.dump() + "\n";
}

std::string steer_state_json(const JobResult& result, const SteerPicture& picture) {
  json j;
  j["format"] = "hddcal.steer.v1";
  j["version"] = 1;
  j["updated_utc"] = format_iso_utc(std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count());
  j["compute_ms"] = nullptr;
  j["error"] = nullptr, j["error_utc"] = nullptr;
  j["job"] = result.job.name;
  const json r = result_json(result);
  for (const auto& [k, v] : r.items()) j[k] = v;
  j["picture"] = picture_json(picture);
  return j.dump() + "\n";
}

std::string steer_page_html(const std::string& title, const std::string& state) {
  std::string page(reinterpret_cast<const char*>(detail::embedded_steer_html), detail::embedded_steer_html_size);
  std::string safe;
  for (const char c : title) {
    if (c == '<') safe += "&lt;";
    else if (c == '>') safe += "&gt;";
    else if (c == '&') safe += "&amp;";
    else if (static_cast<unsigned char>(c) >= 0x20) safe += c;
  }
  for (std::size_t at = page.find("TITLE"); at != std::string::npos; at = page.find("TITLE", at + safe.size()))
    page.replace(at, 5, safe);
  // The state embedded as JSON in a script element of its own: "</" written "<\/" (the same
  // JSON) so that no text in it ends the element.
  std::string embedded;
  if (!state.empty()) {
    embedded = "<script id=\"state\" type=\"application/json\">";
    for (std::size_t i = 0; i < state.size(); ++i) {
      if (state[i] == '<' && i + 1 < state.size() && state[i + 1] == '/') embedded += "<\\";
      else embedded += state[i];
    }
    embedded += "</script>";
  }
  const std::size_t at = page.find("STATE_SCRIPT");
  if (at != std::string::npos) page.replace(at, 12, embedded);
  return page;
}

}  // namespace hddcal
