#include "hddcal/navigation/survey/reference_shots.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/navigation/survey/survey.hpp"
#include "hddcal/navigation/survey/survey_uncertainty.hpp"

namespace hddcal {

void ReferenceShotsOptions::validate() const {
  if (!(std::isfinite(line_azimuth_deg) && line_azimuth_deg >= -360 && line_azimuth_deg <= 360))
    throw ArgumentError(fmt::format("the line's azimuth {:g}° lies outside −360…360°", line_azimuth_deg));
  if (!(line_azimuth_sigma_deg >= 0 && line_azimuth_sigma_deg <= 10))
    throw ArgumentError("the line's azimuth σ must lie in 0…10°");
  if (!(housing_sigma_deg >= 0 && housing_sigma_deg <= 10)) throw ArgumentError("the housing's σ on the line must lie in 0…10°");
  if (!(family_alpha > 0 && family_alpha < 0.5)) throw ArgumentError("the spots' false-alarm rate must lie in (0, 0.5)");
}

namespace {

/// One shot reduced: the declination it gives (rad), its field (nT), dip (rad), gravity (mg),
/// and its azimuth σ² from the noise alone and from the calibration alone (rad²).
struct Shot {
  bool forward = true;
  double declination = 0, field = 0, dip = 0, gravity = 0, noise_var = 0, calibration_var = 0;
};

std::size_t id_column(const SensorLog& log, const char* name) {
  const auto it = std::find(log.id_names.begin(), log.id_names.end(), name);
  if (it == log.id_names.end()) throw InputError(log.source, 1, 1, fmt::format("reference shots need a '{}' column", name));
  return static_cast<std::size_t>(it - log.id_names.begin());
}

/// The shots of every spot, in the order the spots first appear.
std::vector<std::pair<std::string, std::vector<Shot>>> shots_by_spot(const SensorLog& log, const Calibration& cal,
                                                                       double line_rad) {
  const std::size_t st = id_column(log, "station"), dir = id_column(log, "direction");
  const std::vector<double> noise = survey_noise(log.triads, &cal);
  std::vector<double> none = noise;  // the calibration's part alone: the noise a millionth
  for (double& x : none) x *= 1e-6;
  std::vector<std::pair<std::string, std::vector<Shot>>> out;
  for (const auto& row : log.rows) {
    const std::string& d = row.ids[dir];
    if (d != "forward" && d != "back")
      throw InputError(log.source, row.line, 1, fmt::format("direction '{}': forward or back along the line", d.substr(0, 20)));
    const SurveyStation s = survey_station(log.triads, row.readings, &cal);
    Shot shot;
    shot.forward = d == "forward";
    shot.declination = wrap_pi(line_rad + (shot.forward ? 0.0 : kPi) - s.orientation.azimuth);
    shot.field = s.field_nT, shot.dip = s.dip, shot.gravity = s.gravity_mg;
    const double full = survey_sigma(log.triads, row.readings, &cal, noise).azimuth;
    shot.calibration_var = std::pow(survey_sigma(log.triads, row.readings, &cal, none).azimuth, 2);
    shot.noise_var = std::max(full * full - shot.calibration_var, 0.0);
    auto it = std::find_if(out.begin(), out.end(), [&](const auto& p) { return p.first == row.ids[st]; });
    if (it == out.end()) it = out.insert(out.end(), {row.ids[st], {}});
    it->second.push_back(shot);
  }
  return out;
}

/// A spot's means: each quantity the mean of its forward shots' mean and its back shots'.
ReferenceSpot reduce_spot(const std::string& name, const std::vector<Shot>& shots, const std::vector<double>& noise,
                          double housing_rad, const std::string& source) {
  ReferenceSpot spot;
  spot.name = name;
  double sum[2][4] = {};
  double noise_var = 0;
  for (const Shot& s : shots) {
    const int k = s.forward ? 0 : 1;
    (s.forward ? spot.forward : spot.back) += 1;
    sum[k][0] += s.declination, sum[k][1] += s.field, sum[k][2] += s.dip, sum[k][3] += 1;
    noise_var += s.noise_var;
  }
  if (spot.forward == 0 || spot.back == 0)
    throw InputError(source, 0, 0, fmt::format("spot '{}' has {} forward and {} back shots: each spot needs both (their mean "
                                               "cancels the housing's misalignment on the line)",
                                               name, spot.forward, spot.back));
  const auto mean = [&](int q) { return 0.5 * (sum[0][q] / sum[0][3] + sum[1][q] / sum[1][3]); };
  spot.declination_rad = mean(0), spot.field_nT = mean(1), spot.dip_rad = mean(2);
  // The mean of two means: each direction's n_k shots weigh 1/(4 n_k²) each.
  const double w = 0.25 * (1.0 / spot.forward + 1.0 / spot.back);
  const double mag_sigma = noise.back() / std::sqrt(static_cast<double>(noise.size() - 1));  // the mean magnetometer's
  spot.declination_sigma_rad = std::sqrt(w * (noise_var / static_cast<double>(shots.size()) + housing_rad * housing_rad));
  spot.field_sigma_nT = mag_sigma * std::sqrt(w);
  spot.dip_sigma_rad = std::hypot(mag_sigma / std::max(spot.field_nT, 1.0), noise.front() / 1000.0) * std::sqrt(w);
  return spot;
}

/// The weighted mean of quantity `q` over the used spots but `skip`, and its σ.
std::pair<double, double> others_mean(const std::vector<ReferenceSpot>& spots, std::size_t skip, int q) {
  double sw = 0, sx = 0;
  for (std::size_t i = 0; i < spots.size(); ++i) {
    if (i == skip || !spots[i].used) continue;
    const double s = q == 0 ? spots[i].declination_sigma_rad : q == 1 ? spots[i].field_sigma_nT : spots[i].dip_sigma_rad;
    const double x = q == 0 ? spots[i].declination_rad : q == 1 ? spots[i].field_nT : spots[i].dip_rad;
    sw += 1 / (s * s), sx += x / (s * s);
  }
  return {sx / sw, std::sqrt(1 / sw)};
}

/// The two-sided normal threshold z of the Šidák rate for `tests` tests at family rate `alpha`.
double sidak_z(double alpha, std::size_t tests) {
  const double per = 1.0 - std::pow(1.0 - alpha, 1.0 / static_cast<double>(tests));
  double lo = 0, hi = 40;
  for (int i = 0; i < 100; ++i) (std::erfc(0.5 * (lo + hi) / std::sqrt(2.0)) > per ? lo : hi) = 0.5 * (lo + hi);
  return 0.5 * (lo + hi);
}

/// Leaves out the spot furthest from the others (in σ of the difference, over field, dip and
/// declination) while it lies beyond the family-wise threshold; the worst first, never one
/// while a worse is kept.
void leave_out_disagreeing(std::vector<ReferenceSpot>& spots, double family_alpha) {
  static const char* names[] = {"declination", "total field", "dip"};
  const double limit = sidak_z(family_alpha, 3 * spots.size());
  for (;;) {
    int used = 0;
    for (const auto& s : spots) used += s.used;
    if (used < 3) return;  // two that disagree cannot say which is wrong
    double worst = 0;
    std::size_t at = 0;
    int what = 0;
    for (std::size_t i = 0; i < spots.size(); ++i) {
      if (!spots[i].used) continue;
      for (int q = 0; q < 3; ++q) {
        const auto [m, sm] = others_mean(spots, i, q);
        const double x = q == 0 ? spots[i].declination_rad : q == 1 ? spots[i].field_nT : spots[i].dip_rad;
        const double s = q == 0 ? spots[i].declination_sigma_rad : q == 1 ? spots[i].field_sigma_nT : spots[i].dip_sigma_rad;
        const double z = std::abs(x - m) / std::hypot(s, sm);
        if (z > worst) worst = z, at = i, what = q;
      }
    }
    if (worst <= limit) return;
    spots[at].used = false;
    spots[at].reason =
        fmt::format("its {} lies {:.1f}σ from the other spots' (beyond {:.2f}σ; steel near it?)", names[what], worst, limit);
  }
}

}  // namespace

ReferenceShots reference_from_shots(const SensorLog& log, const Calibration& cal, const ReferenceShotsOptions& options) {
  options.validate();
  const double line = deg2rad(options.line_azimuth_deg), housing = deg2rad(options.housing_sigma_deg);
  const auto by_spot = shots_by_spot(log, cal, line);
  const std::vector<double> noise = survey_noise(log.triads, &cal);
  ReferenceShots out;
  double calibration_var = 0, gravity = 0;
  int shots = 0;
  for (const auto& [name, s] : by_spot) {
    out.spots.push_back(reduce_spot(name, s, noise, housing, log.source));
    for (const Shot& x : s) calibration_var += x.calibration_var, gravity += x.gravity, ++shots;
  }
  leave_out_disagreeing(out.spots, options.family_alpha);
  for (const auto& s : out.spots) out.used += s.used;
  if (out.used < 2)
    throw InconsistentError(fmt::format("{}: {} spot{} agree: reference shots need two at least (more spots, away from steel)",
                                        log.source, out.used, out.used == 1 ? "" : "s"));
  auto [dec, dec_sigma] = others_mean(out.spots, out.spots.size(), 0);
  auto [field, field_sigma] = others_mean(out.spots, out.spots.size(), 1);
  auto [dip, dip_sigma] = others_mean(out.spots, out.spots.size(), 2);
  SiteReference& r = out.reference;
  r.declination_rad = dec, r.field_nT = field, r.dip_rad = dip;
  // Common to every spot: the calibration's azimuth σ (the shots' mean) and the line's.
  r.declination_sigma_rad = std::sqrt(dec_sigma * dec_sigma + calibration_var / shots + std::pow(deg2rad(options.line_azimuth_sigma_deg), 2));
  r.field_sigma_nT = field_sigma, r.dip_sigma_rad = dip_sigma;
  r.gravity_m_s2 = gravity / shots * 9.80665e-3;
  return out;
}

std::string reference_shots_to_json(const ReferenceShots& shots, const ReferenceShotsOptions& options,
                                    const ReferenceProvenance& provenance, const SiteReference* model) {
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(site_reference_to_json(shots.reference, provenance));
  j["Source"] = "reference shots";
  j["Line azimuth (deg)"] = options.line_azimuth_deg;
  j["Line azimuth sigma (deg)"] = options.line_azimuth_sigma_deg;
  j["Housing on the line sigma (deg)"] = options.housing_sigma_deg;
  auto& spots = j["Spots"] = nlohmann::ordered_json::array();
  for (const ReferenceSpot& s : shots.spots) {
    nlohmann::ordered_json o{{"Spot", s.name}, {"Forward shots", s.forward}, {"Back shots", s.back},
                             {"Btotal (nT)", s.field_nT}, {"Btotal sigma (nT)", s.field_sigma_nT},
                             {"Dip (deg)", rad2deg(s.dip_rad)}, {"Dip sigma (deg)", rad2deg(s.dip_sigma_rad)},
                             {"Declination (deg)", rad2deg(s.declination_rad)},
                             {"Declination sigma (deg)", rad2deg(s.declination_sigma_rad)}, {"Used", s.used}};
    if (!s.used) o["Left out"] = s.reason;
    spots.push_back(o);
  }
  if (model) {
    const SiteReference& r = shots.reference;
    const auto z = [](double d, std::optional<double> a, std::optional<double> b) {
      return d / std::hypot(a.value_or(0.0), b.value_or(0.0));
    };
    const double zf = z(r.field_nT - model->field_nT, r.field_sigma_nT, model->field_sigma_nT);
    const double zi = z(r.dip_rad - model->dip_rad, r.dip_sigma_rad, model->dip_sigma_rad);
    const double zd = z(wrap_pi(r.declination_rad - model->declination_rad), r.declination_sigma_rad, model->declination_sigma_rad);
    j["Model Btotal (nT)"] = model->field_nT;
    j["Model Dip (deg)"] = rad2deg(model->dip_rad);
    j["Model Declination (deg)"] = rad2deg(model->declination_rad);
    j["Btotal difference (sigma)"] = zf, j["Dip difference (sigma)"] = zi, j["Declination difference (sigma)"] = zd;
    if (std::max({std::abs(zf), std::abs(zi), std::abs(zd)}) > 4)
      j["Warning"] = "the shots and the model differ beyond 4σ: the site's crustal anomaly, or a wrong line azimuth";
  }
  return j.dump(2) + "\n";
}

}  // namespace hddcal
