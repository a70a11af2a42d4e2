// The interference estimate of a run on simulated 1 km crossings (simulation/
// bore_simulation: stations every 9.6 m, entry −12°, exit +10°), a BHA of the spec's geometry
// (interference.md: magnetometers at ±0.5 m, steel ahead at 2 m and behind at −2.5 m) with one
// or two poles giving 100–800 nT at the magnetometers and cross-axial fields of tens of nT, the
// local field drawn within the WMM2025's σ of the model that serves as the reference. The unit
// is the "aligned" preset (no misalignment, no offset: its readings are the housing frame), so
// the only errors are the noise and the interference: what the estimate leaves of the latter
// is all there is to see.
#include "hddcal/navigation/survey/interference.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/sensor_log.hpp"
#include "hddcal/navigation/survey/survey.hpp"
#include "hddcal/navigation/survey/survey_uncertainty.hpp"
#include "hddcal/simulation/bore_simulation.hpp"
#include "hddcal/simulation/random.hpp"

using namespace hddcal;

namespace {

/// WMM2025 error model at H ≈ 21 000 nT (its report, table 3): F 138 nT, I 0.20°.
constexpr double kFieldSigma_nT = 138.0, kDipSigma_deg = 0.20;
constexpr double kModelField_nT = 50000.0, kModelDip_deg = 65.0;

BhaGeometry spec_bha(bool two_poles) {
  BhaGeometry g;
  g.magnetometers = {"mag1", "mag2"};
  g.positions_m = {0.5, -0.5};
  g.steel_behind_m = -2.5;
  if (two_poles) g.steel_ahead_m = 2.0;
  return g;
}

struct RunErrors {
  std::vector<double> corrected, clean, uncorrected, sigma;  ///< azimuth errors and σ (deg) per station
  bool determined = true;  ///< every axial term determined
  InterferenceEstimate estimate;
  std::vector<double> poles_nT_m2;  ///< the truth: behind, then ahead
  std::vector<Eigen::Vector2d> cross_axial_nT;
};

/// One crossing at `heading_deg`: its stations surveyed with the estimate's correction, without
/// interference at all (the same noise), and uncorrected.
RunErrors run(double heading_deg, bool two_poles, std::uint64_t seed, InterferenceMode mode, bool interference = true,
              bool one_magnetometer = false, double offset_error_nT = 0.0, bool offset_error_known = true) {
  std::mt19937_64 rng(seed * 7919 + 1);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> N01(0.0, 1.0);
  BoreSpec s;
  s.heading_deg = heading_deg;
  s.seed = seed;
  s.field_N_nT = draw_local_field(kModelField_nT, kModelDip_deg, 0.0, kFieldSigma_nT, kDipSigma_deg, 0.0, seed + 101,
                                  nullptr);
  const BhaGeometry bha = spec_bha(two_poles);
  if (interference) {
    s.bha = bha;
    // Poles giving 100–800 nT at the nearer magnetometer, of either sign.
    auto pole = [&](double d) { return (U(rng) < 0.5 ? -1 : 1) * (100.0 + 700.0 * U(rng)) * d * d; };
    s.poles_nT_m2 = {pole(2.0)};
    if (two_poles) s.poles_nT_m2.push_back(pole(1.5));
    s.cross_axial_nT = {30.0 * draw_vector<2>(N01, rng), 30.0 * draw_vector<2>(N01, rng)};
  }
  SimulationSpec unit = simulation_preset(Preset::Aligned, seed);
  if (one_magnetometer) unit.triads.pop_back();
  const SimulatedBore sim = simulate_bore(unit, s);
  BoreSpec clean_spec = s;
  clean_spec.bha.reset();
  const SimulatedBore clean = simulate_bore(unit, clean_spec);
  const SensorLog log = parse_sensor_log(sim.stations_csv, "bore"), log0 = parse_sensor_log(clean.stations_csv, "clean");
  std::vector<std::vector<Eigen::Vector3d>> readings;
  for (const auto& r : log.rows) readings.push_back(r.readings);
  InterferenceOptions o;
  o.mode = mode;
  o.bha = bha;
  // A calibration's offset errors: a field constant over the run at each magnetometer.
  if (offset_error_nT > 0) {
    std::vector<Eigen::Vector3d> d;
    for (const auto& t : log.triads)
      d.push_back(t.kind == TriadKind::Magnetometer ? Eigen::Vector3d(offset_error_nT * draw_vector<3>(N01, rng))
                                                    : Eigen::Vector3d::Zero());
    for (auto& station : readings)
      for (std::size_t k = 0; k < station.size(); ++k) station[k] += d[k];
    if (offset_error_known)
      for (const auto& t : log.triads)
        o.constant_field_covariance_H.push_back(
            (t.kind == TriadKind::Magnetometer ? offset_error_nT * offset_error_nT : 0.0) * Eigen::Matrix3d::Identity());
  }
  if (one_magnetometer) o.bha->magnetometers.pop_back(), o.bha->positions_m.pop_back();
  o.acc_sigma_mg = unit.acc_noise_mg, o.mag_sigma_nT = unit.mag_noise_nT;
  const ReferencePrior ref{kModelField_nT, deg2rad(kModelDip_deg), kFieldSigma_nT, deg2rad(kDipSigma_deg)};
  RunErrors e;
  e.poles_nT_m2 = s.poles_nT_m2;
  e.cross_axial_nT = s.cross_axial_nT;
  e.estimate = estimate_interference(log.triads, readings, ref, o);
  SurveyOptions corrected;
  corrected.interference_H = e.estimate.correction();
  const std::vector<double> noise(log.triads.size(), 0.0);
  std::vector<double> sigma;
  for (const auto& t : log.triads) sigma.push_back(t.kind == TriadKind::Accelerometer ? unit.acc_noise_mg : unit.mag_noise_nT);
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    const double truth = sim.stations[i].azimuth_deg;
    auto err = [&](const SurveyStation& st) { return rad2deg(wrap_pi(st.orientation.azimuth - deg2rad(truth))); };
    e.corrected.push_back(err(survey_station(log.triads, readings[i], nullptr, corrected)));
    e.uncorrected.push_back(err(survey_station(log.triads, readings[i], nullptr)));
    e.clean.push_back(err(survey_station(log0.triads, log0.rows[i].readings, nullptr)));
    e.sigma.push_back(rad2deg(survey_sigma(log.triads, readings[i], nullptr, sigma, &e.estimate).azimuth));
  }
  for (const auto& t : e.estimate.terms)
    if (t.name.ends_with("axial field")) e.determined &= t.determined;
  return e;
}

/// The azimuth errors of `runs` crossings pooled: RMS corrected, without interference and
/// uncorrected, the 2σ coverage of the corrected ones, the runs whose axial fields are determined.
struct Pooled {
  double corrected = 0, clean = 0, uncorrected = 0, coverage = 0;
  int determined = 0, runs = 0;
};

double rms(const std::vector<double>& v);

Pooled pooled(double heading, bool two_poles, InterferenceMode mode, bool interference, bool one_mag, int runs) {
  std::vector<double> c, c0, u;
  int covered = 0;
  Pooled p;
  p.runs = runs;
  for (int r = 0; r < runs; ++r) {
    const RunErrors e = run(heading, two_poles, static_cast<std::uint64_t>(r + 1), mode, interference, one_mag);
    p.determined += e.determined;
    for (std::size_t i = 0; i < e.corrected.size(); ++i) {
      c.push_back(e.corrected[i]), c0.push_back(e.clean[i]), u.push_back(e.uncorrected[i]);
      covered += std::abs(e.corrected[i]) <= 2 * e.sigma[i];
    }
  }
  p.corrected = rms(c), p.clean = rms(c0), p.uncorrected = rms(u);
  p.coverage = static_cast<double>(covered) / static_cast<double>(c.size());
  return p;
}

double rms(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

}  // namespace

// The estimate's acceptance criteria: wherever the run determines the interference
// the corrected azimuths' RMS error is at most 1.5× that of the same run without interference
// + 0.03°, and the 2σ coverage of the corrected azimuths lies in 88–99.5 % everywhere. 8 runs
// of ~110 stations per heading and BHA.
void expect_criteria(const Pooled& p, const std::string& what) {
  SCOPED_TRACE(what);
  if (p.determined == p.runs) {
    EXPECT_LE(p.corrected, 1.5 * p.clean + 0.03);
  }
  EXPECT_GE(p.coverage, 0.88);
  EXPECT_LE(p.coverage, 0.995);
}

TEST(Interference, MonteCarloOverHeadingsWithTwoMagnetometers) {
  for (bool two : {false, true})
    for (double heading : {0.0, 45.0, 90.0, 225.0, 270.0, 315.0}) {
      const Pooled p = pooled(heading, two, InterferenceMode::Auto, true, false, 8);
      std::printf("auto  %d pole(s) heading %3.0f°: RMS corrected %.4f°, without interference %.4f°, uncorrected %.4f°, "
                  "2σ coverage %.3f, determined %d/%d\n",
                  two ? 2 : 1, heading, p.corrected, p.clean, p.uncorrected, p.coverage, p.determined, p.runs);
      // The dual unit determines the axial field at both magnetometers at every heading.
      EXPECT_EQ(p.determined, p.runs);
      expect_criteria(p, fmt::format("{} pole(s) heading {}", two ? 2 : 1, heading));
      // Interference of 100–800 nT turns the uncorrected azimuths by far more than the noise,
      // except heading North where an axial field hardly turns the azimuth.
      if (heading != 0.0) {
        EXPECT_GT(p.uncorrected, 5 * p.corrected);
      }
    }
}

TEST(Interference, MonteCarloOneMagnetometerAndTheModes) {
  // One magnetometer: multi-station analysis alone. Dual: the difference alone. Msa: the
  // magnetometers' mean against the reference.
  struct Case {
    const char* name;
    InterferenceMode mode;
    bool one_mag;
  };
  for (const Case c : {Case{"one magnetometer", InterferenceMode::Auto, true}, Case{"dual", InterferenceMode::Dual, false},
                       Case{"msa", InterferenceMode::Msa, false}})
    for (bool two : {false, true})
      for (double heading : {0.0, 45.0, 90.0, 225.0, 270.0, 315.0}) {
        const Pooled p = pooled(heading, two, c.mode, true, c.one_mag, 8);
        std::printf("%-16s %d pole(s) heading %3.0f°: RMS corrected %.4f°, without interference %.4f°, "
                    "uncorrected %.4f°, 2σ coverage %.3f, determined %d/%d\n",
                    c.name, two ? 2 : 1, heading, p.corrected, p.clean, p.uncorrected, p.coverage, p.determined,
                    p.runs);
        expect_criteria(p, fmt::format("{} {} pole(s) heading {}", c.name, two ? 2 : 1, heading));
      }
}

TEST(Interference, WithoutInterferenceTheEstimateFindsNone) {
  for (bool one_mag : {false, true})
    for (double heading : {0.0, 90.0, 225.0}) {
      const Pooled p = pooled(heading, true, InterferenceMode::Auto, false, one_mag, 8);
      // No worse than the uncorrected survey, within the acceptance margin; covered as everywhere.
      expect_criteria(p, fmt::format("no interference, heading {}", heading));
      EXPECT_LE(p.corrected, 1.5 * p.uncorrected + 0.03);
      // And the axial fields found are zero within 3σ in every run.
      for (std::uint64_t seed = 1; seed <= 8; ++seed) {
        const RunErrors e = run(heading, true, seed, InterferenceMode::Auto, false, one_mag);
        for (const auto& t : e.estimate.terms)
          if (t.name.ends_with("axial field")) {
            EXPECT_LE(std::abs(t.value), 3 * t.sigma) << t.name << " seed " << seed;
          }
      }
    }
}

TEST(Interference, ALevelBoreHeadingEastCannotTellTheAxialField) {
  // One magnetometer, a bore within 0.1° of level heading magnetic East: |B| and the dip see
  // an axial field only through cos(axis, field) ≤ sin 0.1° sin 65° = 0.0016, so 300 nT of it
  // stays within the noise. The estimate must say so and keep the prior's σ, never a confident
  // wrong value: the corrected azimuths' σ covers the 0.8° the field turns them by.
  BoreSpec s;
  s.heading_deg = 90.0, s.entry_deg = 0.1, s.exit_deg = 0.1, s.depth_m = 0.5, s.radius_m = 100.0, s.length_m = 600.0;
  s.field_N_nT = Eigen::Vector3d(kModelField_nT * std::cos(deg2rad(kModelDip_deg)), 0.0,
                                 kModelField_nT * std::sin(deg2rad(kModelDip_deg)));
  BhaGeometry bha = spec_bha(false);
  bha.magnetometers = {"mag1"}, bha.positions_m = {0.5};
  s.bha = bha;
  s.poles_nT_m2 = {300.0 * 3.0 * 3.0};  // 300 nT at mag1, 3 m ahead of the pole
  SimulationSpec unit = simulation_preset(Preset::Aligned, 5);
  unit.triads.pop_back();
  const SimulatedBore sim = simulate_bore(unit, s);
  const SensorLog log = parse_sensor_log(sim.stations_csv, "bore");
  std::vector<std::vector<Eigen::Vector3d>> readings;
  for (const auto& r : log.rows) readings.push_back(r.readings);
  InterferenceOptions o;
  o.bha = bha;
  o.acc_sigma_mg = unit.acc_noise_mg, o.mag_sigma_nT = unit.mag_noise_nT;
  const ReferencePrior ref{kModelField_nT, deg2rad(kModelDip_deg), kFieldSigma_nT, deg2rad(kDipSigma_deg)};
  const InterferenceEstimate e = estimate_interference(log.triads, readings, ref, o);
  EXPECT_EQ(e.mode, InterferenceMode::Msa);
  const auto field = std::find_if(e.terms.begin(), e.terms.end(), [](const auto& t) {
    return t.kind == InterferenceTermKind::AxialField && t.triad == "mag1";
  });
  ASSERT_NE(field, e.terms.end());
  EXPECT_FALSE(field->determined);
  EXPECT_GT(field->sigma, 0.5 * 1000.0);  // the prior's 1000 nT, hardly narrowed
  // one magnetometer, a reference: the only reason is the geometry (a level run heading E or W)
  EXPECT_EQ(field->reasons, std::vector<UndeterminedReason>{UndeterminedReason::AxisAcrossTheField}) << field->why;
  bool noted = false;
  for (const auto& n : e.notes) noted |= n.find("mag1 axial field is not determined") != std::string::npos;
  EXPECT_TRUE(noted);
  SurveyOptions corrected;
  corrected.interference_H = e.correction();
  const std::vector<double> sigma{unit.acc_noise_mg, unit.mag_noise_nT};
  for (std::size_t i = 0; i < readings.size(); i += 10) {
    const double err = wrap_pi(survey_station(log.triads, readings[i], nullptr, corrected).orientation.azimuth -
                               deg2rad(sim.stations[i].azimuth_deg));
    const double sg = survey_sigma(log.triads, readings[i], nullptr, sigma, &e).azimuth;
    EXPECT_GT(rad2deg(sg), 1.0);  // 1000 nT / 21 000 nT ≈ 2.7°
    EXPECT_LE(std::abs(err), 2 * sg);
  }
}

TEST(Interference, AnOutlierStationIsNamedAndRejected) {
  // A station read with 2000 nT of error on mag2 (a bump, a joint not settled) is rejected and
  // named; the correction of the others is as without it.
  BoreSpec s;
  s.heading_deg = 90.0;
  s.bha = spec_bha(true);
  s.poles_nT_m2 = {-400.0 * 4.0, 300.0 * 2.25};
  SimulationSpec unit = simulation_preset(Preset::Aligned, 2);
  const SimulatedBore sim = simulate_bore(unit, s);
  const SensorLog log = parse_sensor_log(sim.stations_csv, "bore");
  std::vector<std::vector<Eigen::Vector3d>> readings;
  std::vector<std::string> labels;
  for (const auto& r : log.rows) readings.push_back(r.readings), labels.push_back("S" + r.ids[0]);
  InterferenceOptions o;
  o.bha = s.bha;
  o.acc_sigma_mg = unit.acc_noise_mg, o.mag_sigma_nT = unit.mag_noise_nT;
  const ReferencePrior ref{kModelField_nT, deg2rad(kModelDip_deg), kFieldSigma_nT, deg2rad(kDipSigma_deg)};
  const InterferenceEstimate clean = estimate_interference(log.triads, readings, ref, o, labels);
  readings[40][2] += Eigen::Vector3d(1200.0, -1600.0, 0.0);
  const InterferenceEstimate e = estimate_interference(log.triads, readings, ref, o, labels);
  ASSERT_EQ(e.stations.size(), readings.size());
  EXPECT_TRUE(e.stations[40].rejected);
  int rejected = 0;
  for (const auto& st : e.stations) rejected += st.rejected;
  EXPECT_EQ(rejected, 1);
  bool named = false;
  for (const auto& n : e.notes) named |= n.find("station S40") != std::string::npos && n.find("rejected") != std::string::npos;
  EXPECT_TRUE(named);
  // The axial fields as without the bump, within a tenth of their σ.
  for (std::size_t k = 1; k < 3; ++k)
    EXPECT_NEAR(e.field_at(k)[0], clean.field_at(k)[0], 0.1 * std::sqrt((e.field_map[k].row(0) * e.covariance *
                                                                       e.field_map[k].row(0).transpose()).value()));
}

TEST(Interference, ModesTheUnitOrTheReferenceCannotServeAreRefused) {
  SimulationSpec unit = simulation_preset(Preset::Aligned, 2);
  unit.triads.pop_back();
  const SimulatedBore sim = simulate_bore(unit, BoreSpec{});
  const SensorLog log = parse_sensor_log(sim.stations_csv, "bore");
  std::vector<std::vector<Eigen::Vector3d>> readings;
  for (const auto& r : log.rows) readings.push_back(r.readings);
  InterferenceOptions o;
  o.mode = InterferenceMode::Dual;  // one magnetometer: no difference
  EXPECT_THROW(estimate_interference(log.triads, readings, std::nullopt, o), ArgumentError);
  o.mode = InterferenceMode::Msa;  // no reference
  EXPECT_THROW(estimate_interference(log.triads, readings, std::nullopt, o), ArgumentError);
  o.mode = InterferenceMode::Auto;  // neither
  EXPECT_THROW(estimate_interference(log.triads, readings, std::nullopt, o), ArgumentError);
  o.mode = InterferenceMode::Off;
  EXPECT_TRUE(estimate_interference(log.triads, readings, std::nullopt, o).empty());
  o.mode = InterferenceMode::Auto;
  o.axial_prior_nT = 0;
  EXPECT_THROW(o.validate(), ArgumentError);
  BhaGeometry bad = spec_bha(true);
  bad.positions_m[0] = 2.5;  // ahead of the steel ahead
  EXPECT_THROW(bad.validate(), ArgumentError);
}

// Readings that are not of the model (a unit read without its calibration, or with another
// unit's, or with an offset that moved) are refused as inconsistent, in every mode, instead of
// a solver abort or a run whose stations are all rejected: the "random" preset's raw readings
// (triads up to 3° askew, offsets of tens of mg and hundreds of nT) taken for the housing frame;
// the aligned unit with its accelerometer's y reading off by 10 mg and by 5 mg (the given noise
// 0.3 mg: 15–30σ). An offset within the calibration's σ (0.02 mg) is taken.
TEST(Interference, ReadingsThatDoNotFitTheModelAreRefused) {
  BoreSpec s;
  s.heading_deg = 30.0;
  s.bha = spec_bha(true);
  s.poles_nT_m2 = {-400.0 * 4.0, 300.0 * 2.25};
  const ReferencePrior ref{kModelField_nT, deg2rad(kModelDip_deg), kFieldSigma_nT, deg2rad(kDipSigma_deg)};
  auto readings_of = [](const SimulatedBore& sim, SensorLog& log) {
    log = parse_sensor_log(sim.stations_csv, "bore");
    std::vector<std::vector<Eigen::Vector3d>> r;
    for (const auto& row : log.rows) r.push_back(row.readings);
    return r;
  };
  SensorLog log;
  const auto raw = readings_of(simulate_bore(simulation_preset(Preset::Random, 5), s), log);
  for (auto mode : {InterferenceMode::Auto, InterferenceMode::Dual, InterferenceMode::Msa}) {
    InterferenceOptions o;
    o.mode = mode;
    o.bha = s.bha;
    EXPECT_THROW(estimate_interference(log.triads, raw, ref, o), InconsistentError) << to_string(mode);
    o.acc_sigma_mg = 0.3, o.mag_sigma_nT = 3.0;  // a calibration's noise: given
    EXPECT_THROW(estimate_interference(log.triads, raw, ref, o), InconsistentError) << to_string(mode);
  }
  const SimulationSpec unit = simulation_preset(Preset::Aligned, 5);
  const auto aligned = readings_of(simulate_bore(unit, s), log);
  InterferenceOptions o;
  o.bha = s.bha;
  o.acc_sigma_mg = unit.acc_noise_mg, o.mag_sigma_nT = unit.mag_noise_nT;
  for (double moved_mg : {10.0, 5.0, 0.02}) {
    auto r = aligned;
    for (auto& station : r) station[0].y() += moved_mg;
    if (moved_mg > 1.0) {
      try {
        estimate_interference(log.triads, r, ref, o);
        ADD_FAILURE() << moved_mg << " mg: not refused";
      } catch (const InconsistentError& e) {
        EXPECT_NE(std::string(e.what()).find("acc median residual"), std::string::npos) << e.what();
      }
    } else {
      EXPECT_NO_THROW(estimate_interference(log.triads, r, ref, o));
    }
  }
}

// The poles' σ against their errors over 20 seeds at each of three headings (two poles, mode
// auto), the magnetometers' readings carrying a calibration's offset errors of 20 nT per
// component (a constant field the run takes for interference): with those errors' covariance
// given, every determined pole's error/σ pooled has an RMS within 0.8–1.2 and 88–99.5 % within
// 2σ; without it the σ are the run's alone and too small (RMS beyond 1.3). The corrected
// azimuths do not depend on it: the correction removes the offset error with the interference.
TEST(Interference, PoleSigmaCoverage) {
  for (bool known : {true, false}) {
    std::vector<double> z;
    for (double heading : {45.0, 90.0, 315.0})
      for (std::uint64_t seed = 1; seed <= 20; ++seed) {
        const RunErrors e = run(heading, true, seed, InterferenceMode::Auto, true, false, 20.0, known);
        for (std::size_t p = 0; p < 2; ++p) {
          const InterferenceTerm& t = e.estimate.terms[p];
          if (t.determined) z.push_back((t.value - e.poles_nT_m2[p]) / t.sigma);
        }
      }
    int within = 0;
    for (double v : z) within += std::abs(v) <= 2;
    const double share = static_cast<double>(within) / static_cast<double>(z.size());
    std::printf("poles, offset errors %s: %zu terms, error/σ RMS %.3f, within 2σ %.1f %%\n", known ? "given" : "not given",
                z.size(), rms(z), 100.0 * share);
    if (known) {
      EXPECT_GE(share, 0.88);
      EXPECT_LE(share, 0.995);
      EXPECT_GE(rms(z), 0.8);
      EXPECT_LE(rms(z), 1.2);
    } else {
      EXPECT_GT(rms(z), 1.3);
    }
  }
}

namespace {

/// One crossing surveyed through a calibration that is off by `k` times its own σ: each
/// triad's readings turned by a misalignment error and shifted by an offset error drawn with
/// the calibration's σ × k (misalignments 0.02°, offsets 0.1 mg and 5 nT: a procedure's
/// calibration), the calibration's covariance given to the estimate and to the stations' σ.
/// Returns the corrected azimuths' errors and σ (deg); throws what the estimate throws.
std::pair<std::vector<double>, std::vector<double>> run_with_calibration_error(double heading_deg, std::uint64_t seed,
                                                                              double k) {
  std::mt19937_64 rng(seed * 104729 + 11);
  std::normal_distribution<double> N01(0.0, 1.0);
  BoreSpec s;
  s.heading_deg = heading_deg;
  s.seed = seed;
  s.bha = spec_bha(true);
  s.poles_nT_m2 = {(seed % 2 ? 1 : -1) * 500.0 * 4.0, 300.0 * 2.25};
  s.cross_axial_nT = {Eigen::Vector2d(20.0, -30.0), Eigen::Vector2d(15.0, 10.0)};
  s.field_N_nT = draw_local_field(kModelField_nT, kModelDip_deg, 0.0, kFieldSigma_nT, kDipSigma_deg, 0.0, seed + 101,
                                  nullptr);
  const SimulationSpec unit = simulation_preset(Preset::Aligned, seed);
  const SimulatedBore sim = simulate_bore(unit, s);
  const SensorLog log = parse_sensor_log(sim.stations_csv, "bore");
  constexpr double kMisalignmentSigmaRad = 0.02 * kPi / 180.0;
  Calibration cal;
  std::vector<Eigen::Matrix3d> turn;
  std::vector<Eigen::Vector3d> shift;
  for (const auto& t : log.triads) {
    TriadCalibration tc;
    tc.triad = t;
    const double offset = t.kind == TriadKind::Accelerometer ? 0.1 : 5.0;
    tc.noise_sigma = t.kind == TriadKind::Accelerometer ? unit.acc_noise_mg : unit.mag_noise_nT;
    Eigen::Matrix<double, 6, 1> var;
    var << Eigen::Vector3d::Constant(kMisalignmentSigmaRad * kMisalignmentSigmaRad), Eigen::Vector3d::Constant(offset * offset);
    tc.covariance = var.asDiagonal();
    cal.triads.push_back(tc);
    const Eigen::Vector3d a = k * kMisalignmentSigmaRad * draw_vector<3>(N01, rng);
    turn.push_back((Eigen::AngleAxisd(a.norm(), a.norm() > 0 ? Eigen::Vector3d(a.normalized()) : Eigen::Vector3d::UnitX()))
                       .toRotationMatrix());
    shift.push_back(k * offset * draw_vector<3>(N01, rng));
  }
  std::vector<std::vector<Eigen::Vector3d>> readings;
  for (const auto& r : log.rows) {
    std::vector<Eigen::Vector3d> v;
    for (std::size_t j = 0; j < r.readings.size(); ++j) v.push_back(turn[j] * r.readings[j] + shift[j]);
    readings.push_back(v);
  }
  InterferenceOptions o;
  o.bha = s.bha;
  o.acc_sigma_mg = unit.acc_noise_mg, o.mag_sigma_nT = unit.mag_noise_nT;
  for (const auto& tc : cal.triads)
    o.constant_field_covariance_H.push_back(tc.triad.kind == TriadKind::Magnetometer
                                                ? Eigen::Matrix3d(tc.covariance->bottomRightCorner<3, 3>())
                                                : Eigen::Matrix3d::Zero());
  const ReferencePrior ref{kModelField_nT, deg2rad(kModelDip_deg), kFieldSigma_nT, deg2rad(kDipSigma_deg)};
  const InterferenceEstimate e = estimate_interference(log.triads, readings, ref, o);
  SurveyOptions corrected;
  corrected.interference_H = e.correction();
  std::vector<double> noise;  // grown by the run's misfit beyond the noise, as survey_run does
  for (std::size_t j = 0; j < cal.triads.size(); ++j) noise.push_back(cal.triads[j].noise_sigma * e.noise_scale[j]);
  std::pair<std::vector<double>, std::vector<double>> out;
  Calibration scaled = cal;  // its covariance grown by the run's misfit, as survey_run does
  for (std::size_t j = 0; j < scaled.triads.size(); ++j) *scaled.triads[j].covariance *= e.noise_scale[j] * e.noise_scale[j];
  for (std::size_t i = 0; i < readings.size(); ++i) {
    const SurveyStation st = survey_station(log.triads, readings[i], &cal, corrected);
    out.first.push_back(rad2deg(wrap_pi(st.orientation.azimuth - deg2rad(sim.stations[i].azimuth_deg))));
    out.second.push_back(rad2deg(survey_sigma(log.triads, readings[i], &scaled, noise, &e).azimuth));
  }
  return out;
}

}  // namespace

// The estimate with a calibration a little off: within its σ (k = 1) and twice it (k = 2) the
// corrected azimuths' 2σ coverage pooled over 3 headings × 8 seeds lies in 88–99.5 % (the
// runs answered); far beyond it (k = 40: the magnetometers turned ~1°, offsets moved 200 nT)
// every run is refused as inconsistent, none answers.
TEST(Interference, MonteCarloWithACalibrationOffItsSigma) {
  int covered = 0, n = 0, covered2 = 0, n2 = 0, refused = 0, runs = 0;
  for (double heading : {30.0, 90.0, 300.0})
    for (std::uint64_t seed = 1; seed <= 8; ++seed) {
      const auto [err, sigma] = run_with_calibration_error(heading, seed, 1.0);
      for (std::size_t i = 0; i < err.size(); ++i) covered += std::abs(err[i]) <= 2 * sigma[i], ++n;
      ++runs;
      try {
        const auto [err2, sigma2] = run_with_calibration_error(heading, seed, 2.0);
        for (std::size_t i = 0; i < err2.size(); ++i) covered2 += std::abs(err2[i]) <= 2 * sigma2[i], ++n2;
      } catch (const InconsistentError&) {
      }
      try {
        run_with_calibration_error(heading, seed, 40.0);
      } catch (const InconsistentError&) {
        ++refused;
      }
    }
  const double coverage = static_cast<double>(covered) / n, coverage2 = static_cast<double>(covered2) / n2;
  std::printf("calibration within its σ: 2σ coverage %.3f over %d stations; 2σ off: %.3f over %d; 40σ off: %d of %d "
              "runs refused\n",
              coverage, n, coverage2, n2, refused, runs);
  EXPECT_GE(coverage, 0.88);
  EXPECT_LE(coverage, 0.995);
  EXPECT_GE(coverage2, 0.88);
  EXPECT_LE(coverage2, 0.995);
  EXPECT_EQ(refused, runs);
}


