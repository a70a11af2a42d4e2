// Simulated calibration procedures with known truth. The simulator shares only the
// conventions with the estimators (conventions.md), no code: it builds its rotations from
// Eigen::AngleAxis, so a sign slip in either shows up as a disagreement.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hddcal/core/base_station.hpp"
#include "hddcal/core/nonlinearity.hpp"
#include "hddcal/core/recording.hpp"
#include "hddcal/io/procedure_writer.hpp"

namespace hddcal {

/// The most items one simulation makes of a kind (static shots, tracking epochs, stations per
/// temperature): beyond it a count is a typo (1e8 for 1e3), refused at once rather than
/// filling the memory. A tracking log's samples (epochs × window × rate) are held to
/// kMaxSimulatedSamples, a crossing's coils to kMaxSimulatedCoils.
inline constexpr double kMaxSimulatedItems = 1e6;
inline constexpr double kMaxSimulatedSamples = 1e7;
inline constexpr double kMaxSimulatedCoils = 1e4;
/// Throws ArgumentError "`what`: N is beyond the simulator's limit of …" when `count` exceeds `limit`.
void check_simulated_count(double count, double limit, const char* what);

/// One triad of a simulated unit.
struct SimTriad {
  std::string name;                 ///< column prefix: "acc", "mag1", ...
  TriadKind kind = TriadKind::Magnetometer;
  Eigen::Vector3d misalignment_deg = Eigen::Vector3d::Zero();  ///< [γ azimuth, δ pitch, ε roll]
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();            ///< mg or nT
  /// Non-linearity of the readings (simulate_scatter_procedure only): the linear reading
  /// u = K C f_H is distorted to u_i + s Σ_n d_{i,n} P_n(u_i / s) + s d_i^× (u_i / s)(u_p / s)
  /// before the offset, s the field's magnitude, d in core/nonlinearity.hpp's order, p the
  /// partner of cross-coupling `nonlinearity_cross` (1 or 2; 0: none). The correction hddcal
  /// fits is its inverse, c ≈ −d to first order. All 0: linear.
  std::array<double, kNonlinearTerms> nonlinearity{};
  int nonlinearity_cross = 0;
};

/// A unit and the conditions of its calibration procedure. Units: mg, nT, deg.
struct SimulationSpec {
  std::vector<SimTriad> triads;
  int roll_steps = 24;              ///< steps of the roll turn (equal division of 360°)
  int azimuth_steps = 24;           ///< steps of the azimuth turn
  double gravity_mg = 1000.0;
  /// The Earth's field in W for a unit pointing exactly West (nT): [0, horizontal, vertical].
  Eigen::Vector3d field_W_nT{0.0, 20000.0, 44000.0};
  double acc_noise_mg = 0.3;        ///< σ per component per step
  double mag_noise_nT = 10.0;       ///< σ per component per step
  double step_error_deg = 0.5;      ///< σ of each step angle about its nominal value
  double tilt_deg = 0.03;           ///< σ of the turntable axis' x and y components (deg)
  double pointing_nT = 100.0;       ///< σ of the x field (axis off magnetic West)
  double gradient_nT = 10.0;        ///< σ per component of each magnetometer's own field
  double drift_nT = 0.0;            ///< σ per component of a linear drift over each rotation
  double gravity_rel_sigma = 0.001; ///< relative σ of the gravity magnitude
  bool blank_angles = false;        ///< leave angle_deg empty in the recording
  /// Static shots after the two turns, at orientations uniform over all rotations (group
  /// "scatter"): the recording a long tumble or a segmented log adds (the general model).
  int static_shots = 0;
  /// A roll step (index over the roll shots, in order) whose housing is displaced, as when the
  /// unit was bumped or not settled: pitched by bump_deg about its y axis; −1 = none.
  int bumped_step = -1;
  double bump_deg = 2.0;
  /// The time of each roll and azimuth step, in procedure order: the first at start_utc_s (s
  /// since 1970), each next one step_interval_s later (the turn to it and the dwell), written as
  /// the steps' time_utc. 0: the recording carries no times.
  double step_interval_s = 0.0;
  double start_utc_s = 0.0;
  /// The Earth's field's variation during the procedure: a base station's record (not owned),
  /// whose change since start_utc_s (true north, east, down) is added to the field at each
  /// step's time, turned into W by `declination_deg` (W's x axis points magnetic West, true
  /// azimuth 270° + D). nullptr: the field stays as it is (drift_nT aside). Needs the times.
  const BaseStationRecord* field_variation = nullptr;
  double declination_deg = 0.0;
  std::uint64_t seed = 1;
};

/// The standard unit: one accelerometer and two magnetometers with the given angles and
/// offsets drawn with σ 15 mg and 300 nT from `seed`.
/// Preset "paper": the misalignments of the paper's Table 1; "random": uniform in ±3°;
/// "aligned": zero misalignments and offsets.
enum class Preset {
  Paper,    ///< the misalignments of the paper's Table 1
  Random,   ///< misalignments uniform in ±3°
  Aligned,  ///< zero misalignments and offsets
};
/// "paper", "random", "aligned".
const char* to_string(Preset p);
/// The preset of that name; ArgumentError naming the three for another.
Preset preset_from_string(std::string_view name);
SimulationSpec simulation_preset(Preset preset, std::uint64_t seed);
/// A unit that moved: `delta_deg` [azimuth, pitch, roll] (deg) added to the misalignment of
/// the triad `name`. Throws ArgumentError for a triad the unit does not have or a non-finite turn.
void turn_triad(SimulationSpec& spec, const std::string& name, const Eigen::Vector3d& delta_deg);

/// The true parameters of a simulated procedure (the simulator's own type: it shares the
/// conventions with the estimators, not their code). Angles in radians.
struct SimulatedParameters {
  std::vector<Eigen::Vector3d> angles;   ///< per triad [γ, δ, ε] (rad)
  std::vector<Eigen::Vector3d> offsets;  ///< per triad (mg or nT)
  std::vector<Eigen::Vector3d> fields;   ///< per triad, the field in W ([0, 0, g] for acc; mg or nT)
  std::vector<double> roll, azimuth;     ///< true step angles (rad), in procedure order
  /// The turntable tilt as Θ = Tx(τx) Ty(τy) of sensor_model.hpp (rad).
  Eigen::Vector2d tilt = Eigen::Vector2d::Zero();
};

/// The truth of a simulated procedure.
struct SimulationTruth {
  SimulatedParameters parameters;
  /// Per triad the scalar matrix K of sensor_model.hpp (identity where none was simulated).
  std::vector<Eigen::Matrix3d> scalar_K;
  double gravity_mg = 0.0;
  Eigen::Vector2d tilt_deg = Eigen::Vector2d::Zero();  ///< axis x, y components (deg)
};

struct Simulation {
  Recording recording;
  SimulationTruth truth;
};

/// Simulates the paper's procedure (roll turn, then azimuth turn) for `spec`.
Simulation simulate_procedure(const SimulationSpec& spec);

/// A procedure for units that cannot go on a turntable (the sap6 recordings' procedure,
/// tests/data/sap6/README.md): static shots over the sphere, then roll groups, each rolled
/// about the housing axis through a full turn at one fixed, nearly level pointing, the
/// pointings spread in azimuth. With scalar errors per triad: every sensor axis' sensitivity
/// and non-orthogonality. Units: deg.
struct ScatterSpec {
  int static_shots = 8;          ///< free orientations, uniform over all rotations
  int groups = 2;                ///< roll groups "A", "B", ...
  int group_steps = 8;           ///< shots per group, in equal steps of a full turn
  double group_spacing_deg = 90; ///< azimuth between neighbouring groups' pointings
  double pitch_deg = 5;          ///< pointings' pitch (nose up) uniform in ±this
  double scale_error = 0.01;     ///< each axis' sensitivity 1 + uniform ±this
  double non_orthogonality_deg = 0.5;  ///< each axis pair's non-orthogonality uniform ±this
};

/// Simulates the scatter + roll-group procedure for the unit and noise of `unit` (its step
/// error is the roll angles' σ about nominal, its bumped_step the displaced roll shot; drift,
/// tilt and pointing are not used). Truth
/// misalignments are those of `unit`; the truth's scalar_K holds the scalar errors.
Simulation simulate_scatter_procedure(const SimulationSpec& unit, const ScatterSpec& procedure);

/// A continuous log of the paper's procedure, as a logger records it: the unit dwells at each
/// step, then turns smoothly to the next (and from the roll turn's end to the azimuth turn's
/// start).
struct LogSpec {
  double rate_hz = 100.0;
  double dwell_s = 3.0;  ///< static time per step
  double move_s = 1.5;   ///< motion between steps
  bool marker = true;    ///< a `label` column: "roll" / "azimuth" while static, empty in motion
};
struct SimulatedLog {
  std::string csv;           ///< time_s, [label], acc_*, magK_* per sample
  Recording dwell_means;     ///< the procedure with each step the exact mean of its dwell's samples
  SimulationTruth truth;
};
/// Simulates the log. The per-sample noise is the spec's per-step noise × √(samples per
/// dwell), so the dwell means carry the spec's noise.
SimulatedLog simulate_log(const SimulationSpec& spec, const LogSpec& log);

/// Tracking epochs of a simulated unit (the triads of `spec`, same misalignments and offsets):
/// random poses (any azimuth, pitch ±15°, any roll), the coil at a range drawn uniformly in
/// [min_range_m, max_range_m] within ±30° of the unit's axis ahead, its moment of
/// `moment_Am2` pointing back at the unit, coil-field noise `coil_noise_nT`.
struct TrackingSimSpec {
  int epochs = 300;
  double min_range_m = 5.0, max_range_m = 40.0;
  double moment_Am2 = 2000.0;
  double coil_noise_nT = 0.02;
  Eigen::Vector3d field_N_nT{20000.0, 0.0, 44000.0};
  std::vector<Eigen::Vector3d> mag_positions_H{{0.5, 0.0, 0.0}, {-0.5, 0.0, 0.0}};
  std::uint64_t seed = 2;
};
struct TrackingEpoch {
  std::vector<Eigen::Vector3d> earth;  ///< acc, then magnetometers: raw half-sum readings
  std::vector<Eigen::Vector3d> coil;   ///< per magnetometer: raw half-difference readings
  Eigen::Vector3d moment_N;            ///< A·m²
  Eigen::Vector3d position_N;          ///< truth: coil relative to the reference point (m)
  Eigen::Vector3d pose_rad;            ///< truth: azimuth, pitch, roll
};
std::vector<TrackingEpoch> simulate_tracking(const SimulationSpec& unit, const TrackingSimSpec& spec);

/// Raw tracking logs of a simulated unit (formats.md, "Tracking log"), like the shared
/// examples: per epoch a still unit at a random pose and the coil placed as simulate_tracking
/// places it, sampled at `rate_hz` for `window_s`; per sample white noise (`acc_noise_mg`,
/// `mag_noise_nT`), mains interference of `mains_nT` along one direction common to every
/// magnetometer, the Earth's field drifting by `drift_nT_per_min`, the coil current a square
/// wave of `coil_frequency_hz` settling with time constant `settle_tau_s` after each switch.
/// Synchronous logs carry `coil_state`; asynchronous ones do not, and their coil runs
/// `frequency_error` (relative) off the nominal at a random phase and polarity.
struct TrackingLogSpec {
  TrackingSimSpec placement;       ///< epochs, ranges, moment, field, magnetometer positions, seed
  double rate_hz = 200.0, window_s = 5.0;
  double coil_frequency_hz = 2.0;
  bool synchronous = true;
  double frequency_error = 0.001;
  double acc_noise_mg = 2.0, mag_noise_nT = 1.0;
  double mains_hz = 50.0, mains_nT = 3.0;
  double drift_nT_per_min = 2.0;
  double settle_tau_s = 0.005;
  /// Given placements instead of random ones (a job's coil: the unit still at its station's
  /// pose): per epoch pose_rad, position_N and moment_N (magnetic N); their readings unused.
  /// Empty: placement.epochs random ones.
  std::vector<TrackingEpoch> placements;
  /// Per magnetometer (the unit's order) a field constant over the log (nT, housing frame): the
  /// drill string's interference; empty: none.
  std::vector<Eigen::Vector3d> interference_H;
  /// An `md_m` column of this value (m) on every sample, where set.
  std::optional<double> md_m;
};
struct SimulatedTrackingLog {
  std::string csv;                      ///< the log (time_s, epoch, acc_*, magK_*, [coil_state], coil_m_*)
  std::vector<TrackingEpoch> epochs;    ///< the truth per epoch (position, moment, pose); earth/coil empty
  std::string truth_json;               ///< {"epochs": [...], "cfg": {...}} as the shared examples
};
SimulatedTrackingLog simulate_tracking_log(const SimulationSpec& unit, const TrackingLogSpec& spec);

/// The truth as JSON (the layout of the shared examples' *.truth.json, plus the fields and
/// step angles). The recording's CSV: recording_to_csv (io/procedure_writer.hpp).
std::string truth_to_json(const Simulation& simulation);

}  // namespace hddcal
