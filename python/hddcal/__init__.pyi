# Type stubs of the hddcal package (the native module hddcal._hddcal re-exported).
# Units: mg (accelerometer), nT (magnetometers), m, deg unless a name says otherwise.
import os
from typing import Any, Literal, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

CalibrationDict = dict[str, Any]
"""A calibration in the layout of the JSON format "hddcal.calibration.v1" (formats.md)."""
PathLike = Union[str, os.PathLike[str]]
ArrayLike = npt.ArrayLike

class Error(RuntimeError):
    """Base of every error hddcal raises."""

class ArgumentError(Error):
    """An invalid argument or option (not a data problem)."""

class SolverError(Error):
    """The numerical solver failed (no convergence, non-finite cost)."""

class ObservabilityError(Error):
    """The recording cannot determine a parameter; the message names it."""

class InconsistentError(Error):
    """The inputs contradict each other or their model beyond their sigma; no answer is given."""

class InputError(Error):
    """Bad input data, with its place in the file."""
    file: str
    line: int
    """1-based; 0 = not applicable."""
    column: int
    """1-based; 0 = not applicable."""
    message: str
    """The message without the "file:line:column: " prefix."""

class Recording:
    """A procedure recording (formats.md); steps sorted by (rotation, group, index)."""
    def __init__(
        self,
        triads: Sequence[str],
        rotation: Sequence[Literal["roll", "azimuth", "static"]],
        readings: ArrayLike,
        *,
        group: Optional[Sequence[str]] = None,
        nominal_deg: Optional[ArrayLike] = None,
        time_s: Optional[ArrayLike] = None,
        source: str = "python",
    ) -> None:
        """readings: (steps, triads, 3) in mg / nT, sensor frame; accelerometer first."""
    @property
    def source(self) -> str: ...
    @property
    def triads(self) -> list[str]:
        """Triad names, accelerometer first."""
    @property
    def units(self) -> list[str]:
        """'mg' or 'nT' per triad."""
    @property
    def rotation(self) -> list[str]:
        """Per step: 'roll', 'azimuth' or 'static'."""
    @property
    def group(self) -> list[str]:
        """Per step: roll-group label ('' without the column)."""
    @property
    def index(self) -> npt.NDArray[np.int64]:
        """Per step: order within its rotation and group, from 0."""
    @property
    def nominal_deg(self) -> npt.NDArray[np.float64]:
        """Per step: nominal angle (deg), NaN where not recorded."""
    @property
    def time_s(self) -> npt.NDArray[np.float64]:
        """Per step: time (s), NaN where not recorded."""
    @property
    def line(self) -> npt.NDArray[np.int64]:
        """Per step: 1-based line in the source file (0 if synthetic)."""
    @property
    def readings(self) -> npt.NDArray[np.float64]:
        """(steps, triads, 3): mg or nT, sensor frame."""
    def to_csv(self) -> str:
        """The recording as procedure CSV text (formats.md)."""
    def __len__(self) -> int: ...

def read_procedure(path: PathLike) -> Recording:
    """Reads a procedure recording (CSV). Raises InputError naming file:line:column."""

def write_procedure(recording: Recording, path: PathLike) -> None:
    """Writes a procedure recording (CSV) atomically."""

def calibrate(
    recording: Union[Recording, PathLike],
    method: Literal["ml", "paper"] = "ml",
    *,
    acc_sigma_mg: float = 0.0,
    mag_sigma_nT: float = 0.0,
    estimate_tilt: bool = True,
    compute_covariance: bool = True,
    scalar: Literal["on", "off", "auto"] = "auto",
    huber_sigma: float = 3.0,
    gravity_mg: float = 1000.0,
    nonlinear: Literal["auto", "off"] | dict[str, int | str] = "auto",
    thermal: Union[Recording, PathLike, None] = None,
    t_ref_c: Optional[float] = None,
) -> CalibrationDict:
    """Calibrates the unit; σ = 0 estimates the noise. Angles in the result are in degrees."""

def load_calibration(path: PathLike) -> CalibrationDict:
    """Reads and validates a calibration JSON file."""

def correct(
    calibration: Union[CalibrationDict, PathLike], triad: str, readings: ArrayLike
) -> npt.NDArray[np.float64]:
    """Corrected readings in the housing frame H: f_H = C_sensor_housingᵀ K⁻¹ (m − o) (K = I without a scalar calibration); (n, 3) or (3,)."""

def simulate(
    preset: Literal["paper", "random", "aligned"] = "paper",
    seed: int = 1,
    *,
    roll_steps: int = 24,
    azimuth_steps: int = 24,
    acc_noise_mg: float = 0.3,
    mag_noise_nT: float = 10.0,
    step_error_deg: float = 0.5,
    tilt_deg: float = 0.03,
    pointing_nT: float = 100.0,
    gradient_nT: float = 10.0,
    drift_nT: float = 0.0,
    gravity_mg: float = 1000.0,
    blank_angles: bool = False,
    unit_seed: int | None = None,
    turn: dict[str, tuple[float, float, float]] = {},
) -> tuple[Recording, dict[str, Any]]:
    """Simulates the paper's procedure; returns (recording, truth in the *.truth.json layout)."""

def survey(
    readings: Union[Recording, PathLike, ArrayLike],
    calibration: Union[CalibrationDict, PathLike, None] = None,
    *,
    triads: Optional[Sequence[str]] = None,
    reference_field_nT: Optional[float] = None,
    reference_dip_deg: Optional[float] = None,
    reference_gravity_mg: Optional[float] = None,
    acc_sigma_mg: float = 0.0,
    mag_sigma_nT: float = 0.0,
    interference: str = "off",
    bha: Union[dict[str, Any], PathLike, None] = None,
    reference_field_sigma_nT: Optional[float] = None,
    reference_dip_sigma_deg: Optional[float] = None,
    temperature_c: Optional[Sequence[Optional[float]]] = None,
) -> dict[str, Any]:
    """Orientation (deg) and quality checks per station; keys azimuth_deg, pitch_deg, roll_deg,
    inclination_deg (drilling: from the downward vertical, 90° + pitch), gtotal_mg, btotal_nT, dip_deg, azimuth_per_mag_deg, dg_mg, db_nT,
    ddip_deg (the survey CSV's column names), pass, and the 1σ sigma_azimuth_deg, sigma_inclination_deg,
    sigma_toolface_deg (NaN when no noise is known); azimuth_uncorrected_deg and interference (a
    dict: mode, terms, field_H_nT, stations_rejected, notes; None when off) for the drill
    string's interference estimated from the whole run (interference auto/dual/msa, bha)."""

def track_log(
    path: PathLike,
    calibration: Union[CalibrationDict, PathLike, None] = None,
    *,
    coil_frequency_hz: float = 2.0,
    mains_hz: float = 50.0,
    window_s: float = 0.0,
    coil_moment_N: Optional[ArrayLike] = None,
    mag_positions_H: Optional[ArrayLike] = None,
    coil_moment_sigma: float = 0.0,
    mag_position_sigma_m: float = 0.0,
) -> dict[str, Any]:
    """Fixes of a raw tracking log with their covariances; the keys of track() with
    coil_frequency_hz and samples."""

def path(
    stations: Union[PathLike, ArrayLike],
    model: Optional[PathLike] = None,
    reference: Union[PathLike, dict[str, Any], None] = None,
    *,
    calibration: Union[CalibrationDict, PathLike, None] = None,
    plan: Union[PathLike, ArrayLike, None] = None,
    tie_on: Optional[Sequence[float]] = None,
    plan_tie_on: Optional[Sequence[float]] = None,
    fixes: Optional[PathLike] = None,
) -> dict[str, Any]:
    """Bore path by minimum curvature with its covariance from an OWSG error model (None =
    ISCWSA MWD Rev5 built in; calibration: the sensor terms from the unit's own calibration),
    from tie_on (MD, INC, AZ, NORTH, EAST, TVD; None: the first station at the origin);
    keys md_m, position_N (north, east, TVD; m), tvd_m, covariance_N (n, 3, 3; m²), sources
    (code -> (n, 3, 3)), ellipse_major_m, ellipse_minor_m, ellipse_azimuth_deg; with a plan
    (tied to the survey's start, or at plan_tie_on) plan_position_N, plan_md_m, high_m,
    right_m, along_m, sigma_high_m, sigma_right_m; with fixes (FIXES.csv) the path conditioned
    on the coil fixes, the survey-only one in survey_position_N, survey_covariance_N, and the
    fixes' verdicts in fixes (md_m, normalised_residual, used)."""

def reference(
    latitude_deg: float,
    longitude_deg: float,
    height_m: float,
    date: str,
    *,
    extrapolate: bool = False,
) -> dict[str, Any]:
    """The site's reference field from the WMM2025 (path's REFERENCE.json keys with the model's
    1σ, and north_nT, east_nT, down_nT, horizontal_nT); date YYYY-MM-DD within 2025–2030."""

def track(
    earth: ArrayLike,
    coil: ArrayLike,
    moment_N: ArrayLike,
    calibration: Union[CalibrationDict, PathLike, None] = None,
    *,
    triads: Optional[Sequence[str]] = None,
    mag_positions_H: Optional[ArrayLike] = None,
    initial_N: Optional[ArrayLike] = None,
    coil_noise_nT: float = 0.05,
    acc_sigma_mg: float = 0.0,
    mag_sigma_nT: float = 0.0,
    coil_moment_sigma: float = 0.0,
    mag_position_sigma_m: float = 0.0,
    temperature_c: Optional[Sequence[Optional[float]]] = None,
) -> dict[str, Any]:
    """Coil position per epoch; keys epoch, position_N (n, 3; m, NED), range_m, residual_nT,
    azimuth_deg, pitch_deg, roll_deg, quality, reasons (a list of reason codes per epoch), and (NaN where the noise is unknown)
    covariance_N (n, 3, 3; m²), sigma_N, ellipse_major_m, ellipse_minor_m, ellipse_azimuth_deg,
    snr."""

def read_log(path: PathLike) -> dict[str, Any]:
    """Any recording with acc and magK columns; keys source, triads, coils, ids, readings,
    coil, coil_moment_N."""

def dipole_field(moment: ArrayLike, r: ArrayLike) -> npt.NDArray[np.float64]:
    """Field (nT) of a dipole of moment (A·m²) at offset r (m)."""


def job(
    job: PathLike,
    out_dir: Optional[PathLike] = None,
    *,
    report: bool = False,
    method: str = "ml",
) -> dict[str, Any]:
    """The crossing as one job (JOB.json, hddcal.job.v1) from the unit's raw recordings to the
    fused path: path()'s keys with coils (log, md_m, rel_N, rel_covariance_N, used,
    normalised_residual, reason), log and declination_deg; out_dir: OUT_DIR's files written."""
    ...

def simulate_job(
    folder: PathLike,
    *,
    seed: int = 1,
    poles: int = -1,
    heading_deg: Optional[float] = None,
) -> dict[str, Any]:
    """Writes a simulated job of raw recordings into folder: job (job.json's path),
    truth_position_N (n, 3; m), declination_deg."""
    ...

def intersect(
    stations_a: Union[PathLike, ArrayLike],
    stations_b: Union[PathLike, ArrayLike],
    model: Optional[PathLike] = None,
    reference: Union[PathLike, dict[str, Any], None] = None,
    *,
    model_b: Optional[PathLike] = None,
    tie_on_a: Sequence[float],
    tie_on_b: Sequence[float],
    ranging: PathLike,
) -> dict[str, Any]:
    """Two drill heads meeting: a and b (path()'s dicts, fused), meeting (b_minus_a with its
    covariance, the survey alone's, ahead_m, right_m, up_m, the steer) and the fixes' verdicts."""
    ...

def separation(
    reference_stations: Union[PathLike, ArrayLike],
    offset_stations: Union[PathLike, ArrayLike],
    model: Optional[PathLike] = None,
    reference: Union[PathLike, dict[str, Any], None] = None,
    *,
    model_offset: Optional[PathLike] = None,
    tie_on: Sequence[float],
    tie_on_offset: Sequence[float],
    kick_off: Optional[float] = None,
    radius_m: float = 0.0,
    radius_offset_m: float = 0.0,
    k: float = 3.5,
    surface_margin_m: float = 0.3,
    sigma_pa_m: float = 0.5,
    levels: Optional[Sequence[float]] = None,
    offset_paths: dict[str, PathLike] = {},
    as_built: dict[str, PathLike] = {},
    as_built_sigma_m: Optional[float] = None,
) -> dict[str, Any]:
    """ISCWSA's separation factor at every reference station and each local minimum between
    them (docs/anticollision.md): kind, md_m, offset_md_m, distance_m, clearance_m, sigma_s_m,
    separation_factor, level, highside_deg, offset_direction."""
    ...

def simulate_intersect(
    prefix: str, *, seed: int = 1, length_m: float = 1000.0, gap_m: float = 10.0, raw: bool = False
) -> dict[str, Any]:
    """Writes a simulated intersect (PREFIX.a.stations.csv, ...; with raw also the unit's procedure
    and the ranging stations' tracking logs): tie_on_a, tie_on_b, b_minus_a_true."""
    ...

class Records:
    """A unit's calibration records (SQLite; docs/records.md)."""
    def __init__(self, path: PathLike, *, create: bool = True) -> None: ...
    def store(
        self, calibration: CalibrationDict | PathLike, *, unit: str, procedure: PathLike, date: str | None = None
    ) -> int: ...
    def list(self, unit: str = "") -> list[dict[str, Any]]: ...
    def diff(
        self, unit: str, *, from_date: str | None = None, to_date: str | None = None, false_alarm: float = 0.01
    ) -> dict[str, Any]: ...
    def parameters(self, id: int) -> list[dict[str, Any]]: ...

def records(path: PathLike, *, create: bool = True) -> Records:
    """Opens (creates, unless create=False) a unit's calibration records."""
    ...
