// The crossing simulator. As simulation.cpp: rotations from Eigen::AngleAxis only.
#include "hddcal/simulation/bore_simulation.hpp"

#include "hddcal/core/calendar_date.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/simulation/random.hpp"

namespace hddcal {

namespace {

/// The most stations a simulated crossing may have.
constexpr double kMaxStations = 1e6;
/// Limits of a simulated BHA's poles (nT·m²: 10⁵ nT at 1 m) and cross-axial fields (nT).
constexpr double kMaxPole_nT_m2 = 1e5;
constexpr double kMaxCrossAxial_nT = 1e4;

/// One piece of the design in its vertical plane: the inclination runs linearly in md from
/// inc0 to inc1 (rad) over `length` (m): a straight tangent where they are equal, else a
/// circular arc (constant curvature).
struct Piece {
  double length = 0.0, inc0 = 0.0, inc1 = 0.0;
};

/// The tangent lengths of the entry and the exit, and the level run (m).
struct Layout {
  double entry_tangent = 0.0, exit_tangent = 0.0, level = 0.0;
};

Layout layout(const BoreSpec& s) {
  const double a = s.entry_deg * kDeg, b = s.exit_deg * kDeg, r = s.radius_m;
  Layout l;
  // Each end: a tangent then a bend to level; together they drop (rise) by the depth.
  l.entry_tangent = (s.depth_m - r * (1.0 - std::cos(a))) / std::sin(a);
  l.exit_tangent = (s.depth_m - r * (1.0 - std::cos(b))) / std::sin(b);
  const double entry_h = l.entry_tangent * std::cos(a) + r * std::sin(a);
  const double exit_h = l.exit_tangent * std::cos(b) + r * std::sin(b);
  l.level = s.length_m - entry_h - exit_h;
  return l;
}

std::vector<Piece> pieces(const BoreSpec& s) {
  const Layout l = layout(s);
  const double a = s.entry_deg * kDeg, b = s.exit_deg * kDeg, h = 0.5 * kPi;
  return {{l.entry_tangent, h - a, h - a}, {s.radius_m * a, h - a, h}, {l.level, h, h},
          {s.radius_m * b, h, h + b},      {l.exit_tangent, h + b, h + b}};
}

/// Horizontal and vertical (down) displacement over the first `d` m of a piece.
Eigen::Vector2d advance(const Piece& p, double d) {
  if (p.inc1 == p.inc0) return {d * std::sin(p.inc0), d * std::cos(p.inc0)};
  const double k = (p.inc1 - p.inc0) / p.length;  // curvature, rad/m
  const double i = p.inc0 + k * d;
  return {(std::cos(p.inc0) - std::cos(i)) / k, (std::sin(i) - std::sin(p.inc0)) / k};
}

}  // namespace

void BoreSpec::validate() const {
  for (double v : {length_m, depth_m, radius_m, spacing_m})
    if (!(v > 0) || !std::isfinite(v)) throw ArgumentError("bore: lengths, depth, radius and spacing must be > 0 m");
  for (double v : {entry_deg, exit_deg})
    if (!(v > 0 && v <= 60)) throw ArgumentError("bore: the entry and exit angles must lie in (0°, 60°]");
  if (!std::isfinite(heading_deg) || !std::isfinite(declination_deg) || !field_N_nT.allFinite())
    throw ArgumentError("bore: the heading, declination and field must be finite");
  if (!(tool_sag_deg >= 0 && tool_sag_deg <= 5) || !(tool_misalignment_deg >= 0 && tool_misalignment_deg <= 5))
    throw ArgumentError("bore: the tool's sag and misalignment σ must lie in 0 … 5°");
  if (!(std::abs(md_stretch) <= 0.01) || !(md_sigma_m >= 0 && md_sigma_m <= 1))
    throw ArgumentError("bore: the md stretch must lie within ±1 % and the md's σ in 0 … 1 m");
  const Layout l = layout(*this);
  if (l.entry_tangent < 0 || l.exit_tangent < 0)
    throw ArgumentError(fmt::format("bore: a bend of radius {:g} m does not fit the depth of {:g} m", radius_m, depth_m));
  if (l.level < 0)
    throw ArgumentError(fmt::format("bore: the entry and exit do not fit in {:g} m of length", length_m));
  if (bore_design_length(*this) / spacing_m > kMaxStations)
    throw ArgumentError(fmt::format("bore: more than {:g} stations", kMaxStations));
  if (bha) {
    bha->validate();
    if (poles_nT_m2.size() != static_cast<std::size_t>(bha->num_poles()))
      throw ArgumentError(fmt::format("bore: the BHA has {} pole(s): give one strength each", bha->num_poles()));
  }
  for (double p : poles_nT_m2)
    if (!std::isfinite(p) || std::abs(p) > kMaxPole_nT_m2)
      throw ArgumentError(fmt::format("bore: a pole strength must be finite, within ±{:g} nT·m²", kMaxPole_nT_m2));
  for (const auto& c : cross_axial_nT)
    if (!c.allFinite() || c.cwiseAbs().maxCoeff() > kMaxCrossAxial_nT)
      throw ArgumentError(fmt::format("bore: a cross-axial field must be finite, within ±{:g} nT", kMaxCrossAxial_nT));
}

Eigen::Vector3d bore_interference_at(const BoreSpec& spec, const std::string& name, std::size_t index) {
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  if (!spec.bha) return d;
  const Eigen::VectorXd a = spec.bha->axial_coefficients(name);
  for (Eigen::Index j = 0; j < a.size(); ++j) d[0] += a[j] * spec.poles_nT_m2[static_cast<std::size_t>(j)];
  if (index < spec.cross_axial_nT.size()) d.tail<2>() = spec.cross_axial_nT[index];
  return d;
}

Eigen::Vector3d draw_local_field(double F, double dip_deg, double dec_deg, double sF, double sI, double sD,
                                 std::uint64_t seed, double* drawn_declination_deg) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N01(0.0, 1.0);
  const double f = F + sF * N01(rng), i = (dip_deg + sI * N01(rng)) * kDeg;
  if (drawn_declination_deg) *drawn_declination_deg = dec_deg + sD * N01(rng);
  return {f * std::cos(i), 0.0, f * std::sin(i)};
}

double bore_design_length(const BoreSpec& spec) {
  double total = 0.0;
  for (const Piece& p : pieces(spec)) total += p.length;
  return total;
}

BoreTruthStation bore_design_at(const BoreSpec& spec, double md) {
  Eigen::Vector2d hv = Eigen::Vector2d::Zero();
  double inc = 0.0, left = md;
  const std::vector<Piece> ps = pieces(spec);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const Piece& p = ps[i];
    const bool last = i + 1 == ps.size();
    const double d = last ? left : std::min(left, p.length);
    hv += advance(p, d);
    inc = p.length > 0 ? p.inc0 + (p.inc1 - p.inc0) * d / p.length : p.inc0;
    left -= d;
    if (left <= 0) break;
  }
  BoreTruthStation t;
  t.md_m = t.md_recorded_m = md;
  t.inclination_deg = inc / kDeg;
  t.pitch_deg = t.inclination_deg - 90.0;
  t.azimuth_deg = std::fmod(std::fmod(spec.heading_deg, 360.0) + 360.0, 360.0);
  t.azimuth_true_deg = std::fmod(std::fmod(spec.heading_deg + spec.declination_deg, 360.0) + 360.0, 360.0);
  const double az = t.azimuth_true_deg * kDeg;
  t.position_N = Eigen::Vector3d(hv[0] * std::cos(az), hv[0] * std::sin(az), hv[1]);
  return t;
}

namespace {

/// Each triad's misalignment as a matrix: C = Tz(γ) Ty(δ) Tx(ε), passive.
std::vector<Eigen::Matrix3d> misalignments(const SimulationSpec& unit) {
  std::vector<Eigen::Matrix3d> C;
  for (const auto& t : unit.triads) {
    const Eigen::Vector3d m = t.misalignment_deg * kDeg;
    C.push_back((Eigen::AngleAxisd(m[2], Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(m[1], Eigen::Vector3d::UnitY()) *
                 Eigen::AngleAxisd(m[0], Eigen::Vector3d::UnitZ()))
                    .toRotationMatrix()
                    .transpose());
  }
  return C;
}

/// The housing askew in its hole and the md as recorded (BoreSpec's tool-in-hole terms): the
/// station's angles become the housing's, its position stays the hole's. No draw where a σ is 0.
void tool_in_hole(const BoreSpec& spec, double sag_deg, BoreTruthStation& t, std::normal_distribution<double>& N01,
                  std::mt19937_64& rng) {
  const double sin_i = std::sin(t.inclination_deg * kDeg);
  double d_inc = sag_deg * sin_i, d_az = 0.0;
  if (spec.tool_misalignment_deg > 0) {
    d_inc += spec.tool_misalignment_deg * N01(rng);
    d_az = spec.tool_misalignment_deg * N01(rng) / std::max(sin_i, 0.05);
  }
  t.inclination_deg += d_inc;
  t.pitch_deg = t.inclination_deg - 90.0;
  t.azimuth_deg = std::fmod(t.azimuth_deg + d_az + 360.0, 360.0);
  t.azimuth_true_deg = std::fmod(t.azimuth_true_deg + d_az + 360.0, 360.0);
  t.md_recorded_m = t.md_m * (1 + spec.md_stretch);
  if (spec.md_sigma_m > 0) t.md_recorded_m += spec.md_sigma_m * N01(rng);
}

nlohmann::ordered_json station_json(const BoreTruthStation& t) {
  return nlohmann::ordered_json{{"md_m", t.md_m},           {"md_recorded_m", t.md_recorded_m}, {"inclination_deg", t.inclination_deg},
                                {"azimuth_deg", t.azimuth_deg}, {"azimuth_true_deg", t.azimuth_true_deg},
                                {"pitch_deg", t.pitch_deg},   {"roll_deg", t.roll_deg},
                                {"north_m", t.position_N[0]}, {"east_m", t.position_N[1]},
                                {"tvd_m", t.position_N[2]}};
}

/// The truth's "cfg": the design, the conditions, the interference per magnetometer.
nlohmann::ordered_json bore_config(const SimulationSpec& unit, const BoreSpec& spec,
                                   const nlohmann::ordered_json& interference) {
  const Layout l = layout(spec);
  nlohmann::ordered_json cfg = {
      {"heading_deg", spec.heading_deg}, {"declination_deg", spec.declination_deg}, {"length_m", spec.length_m},
      {"depth_m", spec.depth_m},         {"entry_deg", spec.entry_deg},             {"exit_deg", spec.exit_deg},
      {"radius_m", spec.radius_m},       {"spacing_m", spec.spacing_m},             {"md_total_m", bore_design_length(spec)},
      {"entry_tangent_m", l.entry_tangent}, {"level_m", l.level},                   {"exit_tangent_m", l.exit_tangent},
      {"field_N_nT", {spec.field_N_nT[0], spec.field_N_nT[1], spec.field_N_nT[2]}},
      {"acc_noise_mg", unit.acc_noise_mg}, {"mag_noise_nT", unit.mag_noise_nT},     {"seed", spec.seed},
      {"interference_H_nT", interference},
      {"tool_sag_sigma_deg", spec.tool_sag_deg}, {"tool_misalignment_deg", spec.tool_misalignment_deg},
      {"md_stretch", spec.md_stretch}, {"md_sigma_m", spec.md_sigma_m}};
  if (spec.bha) {
    nlohmann::ordered_json poles = nlohmann::ordered_json::object();
    const auto names = spec.bha->pole_names();
    for (std::size_t j = 0; j < names.size(); ++j) poles[names[j]] = spec.poles_nT_m2[j];
    cfg["poles_nT_m2"] = poles;
  }
  return cfg;
}

}  // namespace

SimulatedBore simulate_bore(const SimulationSpec& unit, const BoreSpec& spec) {
  spec.validate();
  if (unit.triads.empty()) throw ArgumentError("bore: a unit with triads is needed");
  std::mt19937_64 rng(spec.seed);
  std::normal_distribution<double> N01(0.0, 1.0);
  std::uniform_real_distribution<double> U(-180.0, 180.0);
  const std::vector<Eigen::Matrix3d> C = misalignments(unit);
  // The drill string's field in H per triad, constant over the run.
  std::vector<Eigen::Vector3d> interference(unit.triads.size(), Eigen::Vector3d::Zero());
  nlohmann::ordered_json interference_json = nlohmann::ordered_json::object();
  for (std::size_t k = 0, m = 0; k < unit.triads.size(); ++k) {
    if (unit.triads[k].kind != TriadKind::Magnetometer) continue;
    interference[k] = bore_interference_at(spec, unit.triads[k].name, m++);
    interference_json[unit.triads[k].name] = {interference[k][0], interference[k][1], interference[k][2]};
  }
  SimulatedBore out;
  out.entry = bore_design_at(spec, 0.0);
  const double total = bore_design_length(spec);
  std::vector<double> mds;
  for (int k = 1; k * spec.spacing_m < total - 1e-6; ++k) mds.push_back(k * spec.spacing_m);
  mds.push_back(total);
  std::string& csv = out.stations_csv;
  csv = spec.station_interval_s > 0 ? "station,md_m,time_utc" : "station,md_m";
  for (const auto& t : unit.triads) csv += fmt::format(",{0}_x,{0}_y,{0}_z", t.name);
  csv += "\n";
  nlohmann::ordered_json stations = nlohmann::ordered_json::array();
  const double sag = spec.tool_sag_deg > 0 ? spec.tool_sag_deg * N01(rng) : 0.0;  // deg, × sin I
  for (std::size_t i = 0; i < mds.size(); ++i) {
    BoreTruthStation t = bore_design_at(spec, mds[i]);
    t.roll_deg = U(rng);
    tool_in_hole(spec, sag, t, N01, rng);
    // f_H = Tx(R) Ty(P) Tz(A) f_N, from active rotations (A magnetic).
    const Eigen::Matrix3d H_N = (Eigen::AngleAxisd(t.azimuth_deg * kDeg, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(t.pitch_deg * kDeg, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(t.roll_deg * kDeg, Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix()
                                    .transpose();
    csv += fmt::format("{},{:.4f}", i, t.md_recorded_m);
    Eigen::Vector3d varied = Eigen::Vector3d::Zero();  // the base station's change, magnetic north
    if (spec.station_interval_s > 0) {
      const double time = spec.start_utc_s + static_cast<double>(i) * spec.station_interval_s;
      csv.append(1, ',').append(format_iso_utc(time));
      if (spec.field_variation) {
        const Eigen::Vector3d d =
            field_variation_nT(*spec.field_variation, spec.variation_epoch_utc_s.value_or(spec.start_utc_s), time);
        const double D = spec.declination_deg * kDeg;
        varied = {d[0] * std::cos(D) + d[1] * std::sin(D), -d[0] * std::sin(D) + d[1] * std::cos(D), d[2]};
      }
    }
    for (std::size_t k = 0; k < unit.triads.size(); ++k) {
      const bool acc = unit.triads[k].kind == TriadKind::Accelerometer;
      const double sigma = acc ? unit.acc_noise_mg : unit.mag_noise_nT;
      const Eigen::Vector3d f_N = acc ? Eigen::Vector3d(0, 0, unit.gravity_mg) : Eigen::Vector3d(spec.field_N_nT + varied);
      const Eigen::Vector3d m = C[k] * (H_N * f_N + interference[k]) + unit.triads[k].offset +
                                sigma * draw_vector<3>(N01, rng);
      csv += fmt::format(",{:.4f},{:.4f},{:.4f}", m[0], m[1], m[2]);
    }
    csv += "\n";
    auto j = station_json(t);
    j["station"] = i;
    stations.push_back(j);
    out.stations.push_back(t);
  }
  const nlohmann::ordered_json truth = {{"format", "hddcal.bore-truth.v1"},
                                        {"tie_on", station_json(out.entry)},
                                        {"stations", stations},
                                        {"cfg", bore_config(unit, spec, interference_json)}};
  out.truth_json = truth.dump(1) + "\n";
  return out;
}

}  // namespace hddcal
