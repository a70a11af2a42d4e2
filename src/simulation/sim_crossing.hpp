// Private to simulation: what the crossing and the intersect simulators share: the survey's
// errors and the model they follow, a station as surveyed under them, and the tracker's fix of a
// coil (an aligned unit's readings at a true pose, the coil's dipole field with noise, located by
// the tracker with its covariance).
#pragma once

#include <Eigen/Geometry>
#include <random>
#include <vector>

#include <fmt/format.h>

#include <cmath>

#include "hddcal/core/error_model.hpp"
#include "hddcal/core/recording.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/simulation/crossing_simulation.hpp"
#include "hddcal/navigation/tracking/fix_uncertainty.hpp"
#include "hddcal/navigation/tracking/tracking.hpp"
#include "hddcal/simulation/random.hpp"

namespace hddcal {

/// The survey's systematic errors of one crossing (rad, relative).
struct SurveyErrors {
  double declination = 0.0, axial_nT = 0.0, inclination = 0.0, depth_scale = 0.0;
  double sag = 0.0;  ///< the housing's sag in the hole (rad, times sin I)
};

/// A turn from the true frame to the magnetic one: azimuth_magnetic = azimuth_true − declination.
inline Eigen::Matrix3d magnetic_from_true(double declination_deg) {
  return Eigen::AngleAxisd(-declination_deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

/// The error model the simulated errors follow: the systematic draws as S terms, the station
/// noise as R terms, the weighting functions of the ISCWSA codes they stand for.
/// `declination`: the declination term's propagation (S for one crossing, G for two bores
/// sharing the site's reference).
inline ErrorModel crossing_model(const CrossingSpec& s, Propagation declination = Propagation::Systematic) {
  ErrorModel m;
  m.source = "hddcal simulate --crossing";
  m.info.name = "hddcal simulated crossing";
  const auto term = [&](const char* code, const char* what, double magnitude, const char* unit, Propagation p,
                        const char* depth, const char* inc, const char* az) {
    ErrorTerm t;
    t.code = t.weighting = code;
    t.description = what;
    t.reference = m.source;
    t.type = "Sim";
    t.magnitude_as_given = magnitude;
    t.unit = unit;
    t.propagation = p;
    t.depth = depth;
    t.inclination = inc;
    t.azimuth = az;
    m.terms.push_back(t);
  };
  term("DSFS", "Depth scale factor", s.depth_scale, "-", Propagation::Systematic, "MD", "0", "0");
  term("DEC", "Declination error of the reference", s.declination_error_deg, "deg", declination, "0", "0", "1");
  term("AMIL", "Axial interference left uncorrected", s.axial_interference_nT, "nT", Propagation::Systematic, "0", "0",
       "Sin(Inc) * Sin(AzM) / (BField * Cos(Dip))");
  term("IBS", "Inclination bias", s.inclination_bias_deg, "deg", Propagation::Systematic, "0", "1", "0");
  term("AZR", "Azimuth noise per station", s.azimuth_noise_deg, "deg", Propagation::Random, "0", "0", "1");
  term("INR", "Inclination noise per station", s.inclination_noise_deg, "deg", Propagation::Random, "0", "1", "0");
  // The tool in the hole and the depth per station (Type Align and Depth: they do not turn the
  // measured attitude, so not a coil's fix), where the crossing carries them.
  const auto tool = [&](const char* code, const char* what, double magnitude, const char* unit, Propagation p,
                        const char* depth, const char* inc, const char* az, const char* type) {
    if (magnitude <= 0) return;
    term(code, what, magnitude, unit, p, depth, inc, az);
    m.terms.back().type = type;
  };
  tool("SAG", "The housing's sag in the hole", s.tool_sag_deg, "deg", Propagation::Systematic, "0", "Sin(Inc)", "0", "Align");
  tool("XYMI", "The housing's tilt in the hole per station, high side", s.tool_misalignment_deg, "deg", Propagation::Random,
       "0", "1", "0", "Align");
  tool("XYML", "The housing's tilt in the hole per station, lateral", s.tool_misalignment_deg, "deg", Propagation::Random,
       "0", "0", "1 / Sin(Inc)", "Align");
  tool("DRFR", "The md's error per station", s.md_sigma_m, "m", Propagation::Random, "1", "0", "0", "Depth");
  return m;
}

/// One station as surveyed under errors `e`: its md stretched (and off by its own error), its
/// inclination off by the bias and noise, its azimuth by the declination error, the axial
/// interference and noise, both by the housing's sag and tilt in the hole. `dI_dA` receives the
/// attitude's errors (rad), without the housing's tilt: what turns a coil's fix.
inline BoreStation surveyed_station(const CrossingSpec& s, const SurveyErrors& e, const BoreTruthStation& t,
                                    std::normal_distribution<double>& N01, std::mt19937_64& rng, Eigen::Vector2d& dI_dA) {
  const Eigen::Vector3d& F = s.bore.field_N_nT;
  const double B = F.norm(), dip = std::atan2(F[2], F[0]);
  const double inc = t.inclination_deg * kDeg, az_m = t.azimuth_deg * kDeg;
  const double dI = e.inclination + s.inclination_noise_deg * kDeg * N01(rng);
  const double dA = e.declination + e.axial_nT * std::sin(inc) * std::sin(az_m) / (B * std::cos(dip)) +
                    s.azimuth_noise_deg * kDeg * N01(rng);
  // The housing askew in the hole: its sensors measure its own attitude, not the hole's.
  double tool_dI = e.sag * std::sin(inc), tool_dA = 0.0;
  if (s.tool_misalignment_deg > 0) {
    tool_dI += s.tool_misalignment_deg * kDeg * N01(rng);
    tool_dA = s.tool_misalignment_deg * kDeg * N01(rng) / std::sin(inc);
  }
  double md = t.md_m * (1 + e.depth_scale);
  if (s.md_sigma_m > 0) md += s.md_sigma_m * N01(rng);
  BoreStation st{md, inc + dI + tool_dI, wrap_2pi(t.azimuth_true_deg * kDeg + dA + tool_dA), ""};
  st.md_text = fmt::format("{:.4f}", st.md_m);
  dI_dA = {dI, dA};  // what turns a vector the unit measured: the attitude's error alone
  return st;
}

/// The systematic errors of one bore drawn from `s`'s σ (the declination's given: `declination`, rad).
inline SurveyErrors draw_survey_errors(const CrossingSpec& s, double declination, std::normal_distribution<double>& N01,
                                       std::mt19937_64& rng) {
  SurveyErrors e;
  e.declination = declination;
  e.axial_nT = s.axial_interference_nT * N01(rng);
  e.inclination = s.inclination_bias_deg * kDeg * N01(rng);
  e.depth_scale = s.depth_scale * N01(rng);
  if (s.tool_sag_deg > 0) e.sag = s.tool_sag_deg * kDeg * N01(rng);
  return e;
}

/// The coil and the field the tracker works in.
struct TrackerConditions {
  double moment_Am2 = 2000.0;  ///< the coil's moment (A·m²)
  double coil_noise_nT = 0.02;  ///< the coil field's noise per component (nT)
  Eigen::Vector3d field_N_nT{20000.0, 0.0, 44000.0};  ///< the Earth's field, magnetic N (nT)
  /// The moment's direction, magnetic N: up for a coil lying flat on the ground; along its
  /// bore for a coil in a BHA.
  Eigen::Vector3d moment_direction_N{0.0, 0.0, -1.0};
};

/// The tracker's fix of a coil at `coil_N` (true N) from a unit at `unit_N` with magnetic
/// azimuth, pitch, roll `pose` (rad): the readings of an aligned unit without Earth-field
/// noise (the orientation's error is the survey's), the coil's field with noise.
struct TrackerFix {
  Eigen::Vector3d rel_M;    ///< coil − unit, magnetic N (m)
  Eigen::Matrix3d cov_M;    ///< its covariance (m²)
};

inline TrackerFix track_coil(const TrackerConditions& s, const Eigen::Vector3d& rel_M_true, const Eigen::Vector3d& pose,
                             std::mt19937_64& rng) {
  std::normal_distribution<double> N01(0.0, 1.0);
  const Eigen::Matrix3d H_N = (Eigen::AngleAxisd(pose[0], Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(pose[1], Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(pose[2], Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix()
                                  .transpose();
  const std::vector<Triad> triads{{"acc", TriadKind::Accelerometer}, {"mag1", TriadKind::Magnetometer},
                                  {"mag2", TriadKind::Magnetometer}};
  TrackingOptions o;
  o.coil_noise_nT = s.coil_noise_nT;
  const Eigen::Vector3d moment_N = s.moment_Am2 * s.moment_direction_N.normalized();
  std::vector<Eigen::Vector3d> earth{H_N * Eigen::Vector3d(0, 0, 1000.0), H_N * s.field_N_nT,
                                     H_N * s.field_N_nT};
  std::vector<Eigen::Vector3d> coil;
  for (const auto& p_H : o.mag_positions_H)
    coil.push_back(H_N * dipole_field(moment_N, H_N.transpose() * p_H - rel_M_true) +
                   s.coil_noise_nT * draw_vector<3>(N01, rng));
  const CoilFix fix = locate_coil(triads, earth, coil, moment_N, nullptr, o);
  FixInputSigma sigma;
  sigma.earth_noise = {0.0, 0.0, 0.0};
  sigma.coil_noise_nT = s.coil_noise_nT;
  const FixUncertainty u = fix_uncertainty(triads, earth, coil, moment_N, nullptr, o, sigma, fix);
  return {fix.position_N, u.covariance_N};
}


}  // namespace hddcal
