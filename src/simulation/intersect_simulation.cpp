#include "hddcal/simulation/intersect_simulation.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/error_model_reader.hpp"
#include "hddcal/io/path_fixes.hpp"
#include "hddcal/io/procedure_writer.hpp"
#include "hddcal/io/site_reference_json.hpp"
#include "hddcal/navigation/borepath/bore_path.hpp"
#include "hddcal/simulation/simulation.hpp"
#include "simulation/sim_crossing.hpp"

namespace hddcal {
namespace {

/// B's truth at the design's md `s`: the same point, drilled the other way (its md from the exit).
BoreTruthStation reversed(BoreTruthStation t, double total) {
  t.md_m = total - t.md_m;
  t.inclination_deg = 180.0 - t.inclination_deg;
  t.pitch_deg = -t.pitch_deg;
  t.azimuth_deg = std::fmod(t.azimuth_deg + 180.0, 360.0);
  t.azimuth_true_deg = std::fmod(t.azimuth_true_deg + 180.0, 360.0);
  return t;
}

/// One bore surveyed: its truth stations (design md `s` each), their surveyed form, the angle errors.
struct Bore {
  std::vector<BoreTruthStation> truth;
  std::vector<BoreStation> surveyed;
  std::vector<Eigen::Vector2d> angle_error;
  std::string csv = "md,inclination_deg,azimuth_true_deg\n";
};

void survey(const CrossingSpec& s, const SurveyErrors& e, Bore& b, std::normal_distribution<double>& N01,
            std::mt19937_64& rng) {
  for (const auto& t : b.truth) {
    Eigen::Vector2d d;
    const BoreStation st = surveyed_station(s, e, t, N01, rng, d);
    b.csv += fmt::format("{},{:.6f},{:.6f}\n", st.md_text, st.inclination_rad / kDeg, st.azimuth_rad / kDeg);
    b.surveyed.push_back(st);
    b.angle_error.push_back(d);
  }
}

nlohmann::ordered_json truth_stations(const Bore& b) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < b.truth.size(); ++k)
    out.push_back({{"md_m", b.surveyed[k].md_m}, {"md_true_m", b.truth[k].md_m}, {"north_m", b.truth[k].position_N[0]},
                   {"east_m", b.truth[k].position_N[1]}, {"tvd_m", b.truth[k].position_N[2]}});
  return out;
}

nlohmann::ordered_json tie_on_json(const TieOn& t) {
  return {{"md", t.station.md_m}, {"inclination_deg", rad2deg(t.station.inclination_rad)},
          {"azimuth_true_deg", rad2deg(t.station.azimuth_rad)}, {"north_m", t.position_N[0]},
          {"east_m", t.position_N[1]}, {"tvd_m", t.position_N[2]}};
}

/// The turn of A's surveyed orientation at station k from its true one (true frame): its
/// inclination error about the bore's right, then its azimuth error about the vertical.
Eigen::Matrix3d surveyed_turn(const Bore& A, std::size_t k) {
  const double az_t = A.truth[k].azimuth_true_deg * kDeg;
  return (Eigen::AngleAxisd(A.angle_error[k][1], Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(A.angle_error[k][0], bore_right(az_t)))
      .toRotationMatrix();
}

/// A's fixes of B's coil (at B's last station) from A's stations over its last `ranging_m`.
void ranging(const IntersectSimSpec& spec, const Bore& A, const Bore& B, std::mt19937_64& rng, SimulatedIntersect& out) {
  const CrossingSpec& s = spec.crossing;
  std::uniform_real_distribution<double> U(-kPi, kPi);
  const Eigen::Matrix3d T_M = Eigen::AngleAxisd(s.bore.declination_deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d coil_N = B.truth.back().position_N;
  // The coil in B's BHA: its axis B's direction at its last station (magnetic N).
  const BoreTruthStation& bt = B.truth.back();
  const Eigen::Vector3d coil_axis_M = T_M.transpose() * bore_tangent(bt.inclination_deg * kDeg, bt.azimuth_true_deg * kDeg);
  const double a_end = A.truth.back().md_m;
  for (std::size_t k = 0; k < A.truth.size(); ++k) {
    const BoreTruthStation& t = A.truth[k];
    if (t.md_m < a_end - spec.ranging_m - 1e-9) continue;
    const Eigen::Vector3d pose(t.azimuth_deg * kDeg, t.pitch_deg * kDeg, U(rng));
    const TrackerFix tf = track_coil({s.moment_Am2, s.coil_noise_nT, s.bore.field_N_nT, coil_axis_M},
                                     T_M.transpose() * (coil_N - t.position_N), pose, rng);
    const Eigen::Matrix3d R_err = surveyed_turn(A, k);
    RangingFix f;
    f.md_a = std::stod(A.surveyed[k].md_text);  // the md as the stations file has it
    f.md_a_text = A.surveyed[k].md_text;
    f.md_b = std::stod(B.surveyed.back().md_text);
    f.rel_N = R_err * T_M * tf.rel_M;
    f.rel_covariance_N = T_M * tf.cov_M * T_M.transpose();
    out.fixes.push_back(f);
  }
  if (spec.bad_fix >= 0) {
    if (static_cast<std::size_t>(spec.bad_fix) >= out.fixes.size())
      throw ArgumentError(fmt::format("intersect: there is no fix {} to misplace ({} fixes)", spec.bad_fix, out.fixes.size()));
    out.fixes[static_cast<std::size_t>(spec.bad_fix)].rel_N.y() += spec.bad_fix_m;
  }
}

/// The raw recordings of A's fixes (IntersectSimSpec::raw): a unit, its procedure, and per
/// ranging station a tracking log of B's coil with the unit at A's true pose there. Draws from
/// a generator of its own, so that the rest of the intersect is the same with and without.
void raw_recordings(const IntersectSimSpec& spec, const Bore& A, const Bore& B, SimulatedIntersect& out) {
  constexpr std::uint64_t kRawStream = 0x9e3779b97f4a7c15ULL;  // a stream apart from the survey's draws
  const CrossingSpec& s = spec.crossing;
  std::mt19937_64 rng(s.bore.seed ^ kRawStream);
  std::uniform_real_distribution<double> U(-kPi, kPi);
  const SimulationSpec unit = simulation_preset(Preset::Random, rng());
  out.procedure_csv = recording_to_csv(simulate_procedure(unit).recording);
  const Eigen::Matrix3d M_T = magnetic_from_true(s.bore.declination_deg);
  const BoreTruthStation& bt = B.truth.back();
  const Eigen::Vector3d moment_M = s.moment_Am2 * (M_T * bore_tangent(bt.inclination_deg * kDeg, bt.azimuth_true_deg * kDeg));
  const double a_end = A.truth.back().md_m;
  for (std::size_t k = 0; k < A.truth.size(); ++k) {
    const BoreTruthStation& t = A.truth[k];
    if (t.md_m < a_end - spec.ranging_m - 1e-9) continue;
    TrackingLogSpec log;
    log.placement.field_N_nT = s.bore.field_N_nT;
    log.placement.seed = rng();
    log.md_m = std::stod(A.surveyed[k].md_text);
    // The unit reads gravity and the Earth's field as if it stood at A's surveyed orientation
    // (the survey's errors are the unit's own: its interference, its misalignment), so the whole
    // scene turns with it: the pose, the coil's position and moment (magnetic N).
    const Eigen::Matrix3d R_M = M_T * surveyed_turn(A, k) * M_T.transpose();
    const Eigen::Matrix3d N_H = R_M * (Eigen::AngleAxisd(t.azimuth_deg * kDeg, Eigen::Vector3d::UnitZ()) *
                                       Eigen::AngleAxisd(t.pitch_deg * kDeg, Eigen::Vector3d::UnitY()) *
                                       Eigen::AngleAxisd(U(rng), Eigen::Vector3d::UnitX()))
                                          .toRotationMatrix();
    const Eigen::Vector3d pose(std::atan2(N_H(1, 0), N_H(0, 0)), -std::asin(std::clamp(N_H(2, 0), -1.0, 1.0)),
                               std::atan2(N_H(2, 1), N_H(2, 2)));  // z-y-x angles of N_H
    for (int e = 0; e < spec.raw_epochs; ++e) {
      TrackingEpoch ep;
      ep.pose_rad = pose;
      ep.position_N = R_M * M_T * (bt.position_N - t.position_N);
      ep.moment_N = R_M * moment_M;
      log.placements.push_back(ep);
    }
    out.ranging_logs.push_back(simulate_tracking_log(unit, log).csv);
  }
}

}  // namespace

void IntersectSimSpec::validate() const {
  crossing.validate();
  const double total = bore_design_length(crossing.bore);
  if (!(meet_fraction > 0 && meet_fraction < 1)) throw ArgumentError("intersect: the meeting lies within the design (0…1)");
  if (!(gap_m > 0 && ranging_m > 0 && std::isfinite(gap_m) && std::isfinite(ranging_m)))
    throw ArgumentError("intersect: the gap and the ranging span must be > 0");
  const double s = meet_fraction * total;
  if (s - gap_m / 2 < 2 * crossing.bore.spacing_m || s + gap_m / 2 > total - 2 * crossing.bore.spacing_m)
    throw ArgumentError("intersect: each bore needs two stations before the meeting");
  if (raw_epochs < 1 || raw_epochs > 100) throw ArgumentError("intersect: 1–100 epochs per raw tracking log");
}

SimulatedIntersect simulate_intersect(const IntersectSimSpec& spec) {
  spec.validate();
  const CrossingSpec& s = spec.crossing;
  std::mt19937_64 rng(s.bore.seed);
  std::normal_distribution<double> N01(0.0, 1.0);
  const double declination_error = s.declination_error_deg * kDeg * N01(rng);  // the site's: both bores'
  const SurveyErrors ea = draw_survey_errors(s, declination_error, N01, rng);
  const SurveyErrors eb = draw_survey_errors(s, declination_error, N01, rng);
  const double total = bore_design_length(s.bore), meet = spec.meet_fraction * total, dk = s.bore.spacing_m;
  Bore A, B;
  const double a_end = meet - spec.gap_m / 2, b_end = total - (meet + spec.gap_m / 2);  // each bore's own md
  for (int k = 1; k * dk < a_end - 1e-6; ++k) A.truth.push_back(bore_design_at(s.bore, k * dk));
  A.truth.push_back(bore_design_at(s.bore, a_end));
  for (int k = 1; k * dk < b_end - 1e-6; ++k) B.truth.push_back(reversed(bore_design_at(s.bore, total - k * dk), total));
  B.truth.push_back(reversed(bore_design_at(s.bore, total - b_end), total));
  survey(s, ea, A, N01, rng);
  survey(s, eb, B, N01, rng);

  SimulatedIntersect out;
  const Eigen::Vector3d& F = s.bore.field_N_nT;
  out.reference.latitude_rad = 50 * kDeg;
  out.reference.field_nT = F.norm();
  out.reference.dip_rad = std::atan2(F[2], F[0]);
  out.reference.declination_rad = s.bore.declination_deg * kDeg + declination_error;
  const BoreTruthStation entry = bore_design_at(s.bore, 0.0), exit = reversed(bore_design_at(s.bore, total), total);
  out.tie_on_a.station = {0.0, entry.inclination_deg * kDeg, entry.azimuth_true_deg * kDeg, "0"};
  out.tie_on_b.station = {0.0, exit.inclination_deg * kDeg, exit.azimuth_true_deg * kDeg, "0"};
  out.tie_on_b.position_N = exit.position_N;
  out.a = A.surveyed, out.b = B.surveyed;
  for (const auto& t : A.truth) out.a_truth_N.push_back(t.position_N);
  for (const auto& t : B.truth) out.b_truth_N.push_back(t.position_N);
  out.b_minus_a_true = out.b_truth_N.back() - out.a_truth_N.back();
  ranging(spec, A, B, rng, out);
  if (spec.raw) raw_recordings(spec, A, B, out);
  out.a_csv = A.csv, out.b_csv = B.csv;
  out.ranging_csv = ranging_fixes_to_csv(out.fixes);
  out.model_csv = error_model_to_csv(crossing_model(s, Propagation::Global));
  ReferenceProvenance provenance;
  provenance.model = "hddcal simulate --intersect";
  out.reference_json = site_reference_to_json(out.reference, provenance);
  const nlohmann::ordered_json truth = {
      {"format", "hddcal.intersect-truth.v1"},
      {"tie_on_a", tie_on_json(out.tie_on_a)},
      {"tie_on_b", tie_on_json(out.tie_on_b)},
      {"declination_error_deg", declination_error / kDeg},
      {"b_minus_a", {out.b_minus_a_true[0], out.b_minus_a_true[1], out.b_minus_a_true[2]}},
      {"bad_fix", spec.bad_fix},
      {"a", truth_stations(A)},
      {"b", truth_stations(B)}};
  out.truth_json = truth.dump(1) + "\n";
  return out;
}

std::vector<std::pair<std::string, std::string>> intersect_files(const SimulatedIntersect& x, const std::string& prefix) {
  std::vector<std::pair<std::string, std::string>> out{
      {prefix + ".a.stations.csv", x.a_csv},   {prefix + ".b.stations.csv", x.b_csv},
      {prefix + ".ranging.csv", x.ranging_csv}, {prefix + ".model.csv", x.model_csv},
      {prefix + ".reference.json", x.reference_json}, {prefix + ".truth.json", x.truth_json}};
  if (!x.procedure_csv.empty()) out.emplace_back(prefix + ".unit.procedure.csv", x.procedure_csv);
  for (std::size_t i = 0; i < x.ranging_logs.size(); ++i)
    out.emplace_back(fmt::format("{}.ranging-{:02d}.tracklog.csv", prefix, i + 1), x.ranging_logs[i]);
  return out;
}

}  // namespace hddcal
