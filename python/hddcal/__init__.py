"""hddcal: misalignment calibration and navigation of HDD sensor units.

Units and frames follow the project's conventions (docs/conventions.md): accelerometer readings
in mg, magnetometer readings in nT, both in the sensor frame of their triad; corrected vectors
in the housing frame H (x along the housing axis); positions in N (north, east, down) in
metres; angles at this interface in degrees unless a name says otherwise.

Calibrations are plain dicts in the layout of the calibration JSON (format
"hddcal.calibration.v1", docs/formats.md), so ``json.dump(cal, f)`` writes a file the
command-line tool reads, and ``hddcal.load_calibration`` reads one it wrote.
"""
from ._hddcal import (
    ArgumentError,
    Error,
    InconsistentError,
    InputError,
    ObservabilityError,
    Recording,
    Records,
    SolverError,
    calibrate,
    correct,
    dipole_field,
    intersect,
    job,
    load_calibration,
    path,
    read_log,
    read_procedure,
    records,
    reference,
    separation,
    simulate,
    simulate_intersect,
    simulate_job,
    survey,
    track,
    track_log,
    write_procedure,
)

__version__ = "@PROJECT_VERSION@"

__all__ = [
    "ArgumentError",
    "Error",
    "InconsistentError",
    "InputError",
    "ObservabilityError",
    "Recording",
    "Records",
    "SolverError",
    "calibrate",
    "correct",
    "dipole_field",
    "intersect",
    "job",
    "load_calibration",
    "path",
    "read_log",
    "read_procedure",
    "records",
    "reference",
    "separation",
    "simulate",
    "simulate_intersect",
    "simulate_job",
    "survey",
    "track",
    "track_log",
    "write_procedure",
]
