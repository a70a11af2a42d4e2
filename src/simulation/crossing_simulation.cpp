#include "hddcal/simulation/crossing_simulation.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/error_model_reader.hpp"
#include "hddcal/io/site_reference_json.hpp"
#include "hddcal/io/path_fixes.hpp"
#include "hddcal/navigation/borepath/bore_path.hpp"
#include "hddcal/navigation/tracking/fix_uncertainty.hpp"
#include "hddcal/navigation/tracking/tracking.hpp"
#include "hddcal/simulation/random.hpp"
#include "simulation/sim_crossing.hpp"

namespace hddcal {

namespace {

/// The md of the stations where coils are located (true md).
std::vector<std::size_t> coil_stations(const CrossingSpec& s, const std::vector<double>& md_true) {
  std::vector<double> want = s.coil_md_m;
  if (s.coil_spacing_m > 0)
    for (double md = s.coil_spacing_m; md <= md_true.back() + 1e-9; md += s.coil_spacing_m) want.push_back(md);
  std::vector<std::size_t> out;
  for (double md : want) {
    std::size_t best = 0;
    for (std::size_t k = 0; k < md_true.size(); ++k)
      if (std::abs(md_true[k] - md) < std::abs(md_true[best] - md)) best = k;
    if (std::find(out.begin(), out.end(), best) == out.end()) out.push_back(best);
  }
  std::sort(out.begin(), out.end());
  return out;
}


/// The coils beside stations `at`: each located by the tracker in magnetic N from the true
/// pose, then turned to true north and by the station's surveyed orientation error (δI about
/// its right, δA about the vertical: `angle_error`).
void locate_coils(const CrossingSpec& s, const std::vector<BoreTruthStation>& truth,
                  const std::vector<Eigen::Vector2d>& angle_error, const std::vector<std::size_t>& at,
                  SimulatedCrossing& out, std::mt19937_64& rng) {
  std::normal_distribution<double> N01(0.0, 1.0);
  std::uniform_real_distribution<double> U(-kPi, kPi);
  const Eigen::Matrix3d T_M = Eigen::AngleAxisd(s.bore.declination_deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (std::size_t k : at) {
    const BoreTruthStation& t = truth[k];
    const double az_t = t.azimuth_true_deg * kDeg;
    Eigen::Vector3d coil_N = t.position_N + s.coil_right_m * bore_right(az_t);
    coil_N[2] = s.coil_tvd_m;
    const Eigen::Vector3d pose(t.azimuth_deg * kDeg, t.pitch_deg * kDeg, U(rng));
    const TrackerFix tf = track_coil({s.moment_Am2, s.coil_noise_nT, s.bore.field_N_nT}, T_M.transpose() * (coil_N - t.position_N), pose, rng);
    const Eigen::Matrix3d R_err = (Eigen::AngleAxisd(angle_error[k][1], Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(angle_error[k][0], bore_right(az_t)))
                                      .toRotationMatrix();
    PathFix f;
    f.md_m = out.stations[k].md_m;
    f.md_text = out.stations[k].md_text;
    f.coil_N = coil_N + s.coil_sigma_m * draw_vector<3>(N01, rng);
    f.coil_sigma_m = s.coil_sigma_m;
    f.rel_N = R_err * T_M * tf.rel_M;
    f.rel_covariance_N = T_M * tf.cov_M * T_M.transpose();
    out.fixes.push_back(f);
    out.fix_truth_N.push_back(t.position_N);
  }
}

std::string crossing_truth_json(const CrossingSpec& s, const SurveyErrors& e, const BoreTruthStation& entry,
                                const SimulatedCrossing& out, const std::vector<BoreTruthStation>& truth) {
  nlohmann::ordered_json st = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < truth.size(); ++k)
    st.push_back({{"md_m", out.stations[k].md_m}, {"md_true_m", truth[k].md_m},
                  {"north_m", truth[k].position_N[0]}, {"east_m", truth[k].position_N[1]}, {"tvd_m", truth[k].position_N[2]},
                  {"inclination_deg", truth[k].inclination_deg}, {"azimuth_true_deg", truth[k].azimuth_true_deg}});
  const nlohmann::ordered_json truth_j = {
      {"format", "hddcal.crossing-truth.v1"},
      {"tie_on", {{"md", 0.0}, {"inclination_deg", entry.inclination_deg}, {"azimuth_true_deg", entry.azimuth_true_deg},
                  {"north_m", 0.0}, {"east_m", 0.0}, {"tvd_m", 0.0}}},
      {"errors", {{"declination_deg", e.declination / kDeg}, {"axial_interference_nT", e.axial_nT},
                  {"inclination_bias_deg", e.inclination / kDeg}, {"depth_scale", e.depth_scale},
                  {"tool_sag_deg", e.sag / kDeg}, {"tool_misalignment_sigma_deg", s.tool_misalignment_deg},
                  {"md_sigma_m", s.md_sigma_m}}},
      {"bad_fix", s.bad_fix},
      {"bad_fix_east_m", s.bad_fix_east_m},
      {"stations", st}};
  return truth_j.dump(1) + "\n";
}

}  // namespace

void CrossingSpec::validate() const {
  bore.validate();
  for (double v : {declination_error_deg, axial_interference_nT, inclination_bias_deg, depth_scale, azimuth_noise_deg,
                   inclination_noise_deg, coil_sigma_m, coil_noise_nT, tool_sag_deg, tool_misalignment_deg, md_sigma_m})
    if (!(v >= 0 && std::isfinite(v))) throw ArgumentError("crossing: every σ must be a finite number ≥ 0");
  if (!(coil_spacing_m >= 0 && std::isfinite(coil_spacing_m))) throw ArgumentError("crossing: the coil spacing must be ≥ 0");
  if (coil_spacing_m > 0)
    check_simulated_count(bore_design_length(bore) / coil_spacing_m + static_cast<double>(coil_md_m.size()),
                          kMaxSimulatedCoils, "crossing: the coils");
  if (!(coil_noise_nT > 0)) throw ArgumentError("crossing: the coil-field noise must be > 0");
  if (!(moment_Am2 > 0 && moment_Am2 <= 1e6)) throw ArgumentError("crossing: the coil's moment lies in (0, 1e6] A·m²");
  if (!std::isfinite(coil_right_m) || !std::isfinite(coil_tvd_m)) throw ArgumentError("crossing: the coil offset must be finite");
  for (double md : coil_md_m)
    if (!(md > 0 && md <= bore_design_length(bore))) throw ArgumentError("crossing: a coil's md lies beyond the bore");
}

SimulatedCrossing simulate_crossing(const CrossingSpec& s) {
  s.validate();
  std::mt19937_64 rng(s.bore.seed);
  std::normal_distribution<double> N01(0.0, 1.0);
  const SurveyErrors e = draw_survey_errors(s, s.declination_error_deg * kDeg * N01(rng), N01, rng);
  const Eigen::Vector3d& F = s.bore.field_N_nT;
  const double B = F.norm(), dip = std::atan2(F[2], F[0]), dec = s.bore.declination_deg * kDeg;

  SimulatedCrossing out;
  out.reference.latitude_rad = 50 * kDeg;
  out.reference.field_nT = B;
  out.reference.dip_rad = dip;
  out.reference.declination_rad = dec + e.declination;
  const BoreTruthStation entry = bore_design_at(s.bore, 0.0);
  out.tie_on.station = {0.0, entry.inclination_deg * kDeg, entry.azimuth_true_deg * kDeg, "0"};
  const double total = bore_design_length(s.bore);
  std::vector<double> md_true;
  for (int k = 1; k * s.bore.spacing_m < total - 1e-6; ++k) md_true.push_back(k * s.bore.spacing_m);
  md_true.push_back(total);
  out.stations_csv = "md,inclination_deg,azimuth_true_deg\n";
  std::vector<Eigen::Vector2d> angle_error;  // per station: δI, δA (rad)
  std::vector<BoreTruthStation> truth;
  for (double md : md_true) {
    const BoreTruthStation t = bore_design_at(s.bore, md);
    Eigen::Vector2d dI_dA;
    const BoreStation st = surveyed_station(s, e, t, N01, rng, dI_dA);
    out.stations_csv += fmt::format("{},{:.6f},{:.6f}\n", st.md_text, st.inclination_rad / kDeg, st.azimuth_rad / kDeg);
    out.stations.push_back(st);
    out.truth_N.push_back(t.position_N);
    angle_error.push_back(dI_dA);
    truth.push_back(t);
  }
  locate_coils(s, truth, angle_error, coil_stations(s, md_true), out, rng);
  if (s.bad_fix >= 0) {
    if (static_cast<std::size_t>(s.bad_fix) >= out.fixes.size())
      throw ArgumentError(fmt::format("crossing: there is no fix {} to misplace ({} fixes)", s.bad_fix, out.fixes.size()));
    out.fixes[static_cast<std::size_t>(s.bad_fix)].coil_N.y() += s.bad_fix_east_m;
  }
  out.fixes_csv = path_fixes_to_csv(out.fixes);
  out.model_csv = error_model_to_csv(crossing_model(s));
  ReferenceProvenance provenance;
  provenance.model = "hddcal simulate --crossing";
  out.reference_json = site_reference_to_json(out.reference, provenance);
  out.truth_json = crossing_truth_json(s, e, entry, out, truth);
  return out;
}

}  // namespace hddcal
