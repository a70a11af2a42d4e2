"""Survey and tracking from Python against the shared tracking example's truth."""
import numpy as np
import pytest

import hddcal
from conftest import truth


@pytest.fixture(scope="module")
def cal():
    import conftest
    return hddcal.calibrate(hddcal.read_procedure(conftest.DATA / "paper-unit.procedure.csv"))


def test_track_shared_example(data, cal):
    # The bounds the C++ suite holds too: ≤ 0.1 m median and ≤ 0.25 m max at 25–40 m, ≤ 1 % of range everywhere.
    log = hddcal.read_log(data / "paper-unit.tracking.csv")
    assert log["triads"] == ["acc", "mag1", "mag2"] and log["coils"] == ["coil1", "coil2"]
    fix = hddcal.track(log["readings"], log["coil"], log["coil_moment_N"], cal)
    true = truth("paper-unit.tracking.truth.json")
    r = np.array([[t["north_m"], t["east_m"], t["down_m"]] for t in true])
    rng = np.array([t["distance_m"] for t in true])
    err = np.linalg.norm(fix["position_N"] - r, axis=1)
    far = (rng >= 25) & (rng <= 40)
    assert far.sum() >= 4
    assert np.median(err[far]) <= 0.1 and err[far].max() <= 0.25
    assert np.all(err / rng <= 0.01)
    np.testing.assert_allclose(fix["range_m"], np.linalg.norm(fix["position_N"], axis=1), rtol=1e-9)
    # Without calibration the 1–3° misalignments cost about half a metre at 30 m.
    raw = hddcal.track(log["readings"], log["coil"], log["coil_moment_N"])
    assert np.median(np.linalg.norm(raw["position_N"] - r, axis=1)[far]) >= 0.5
    # Each epoch's reasons as a list of codes, the quality their ';'-joined text: a fix located
    # without a calibration is marked uncalibrated, whatever else it has.
    for q, reasons in zip(raw["quality"], raw["reasons"]):
        assert "uncalibrated" in reasons and q == ";".join(reasons)
    for q, reasons in zip(fix["quality"], fix["reasons"]):
        assert "uncalibrated" not in reasons and q == (";".join(reasons) or "ok")


def test_survey_orientation_of_tracking_epochs(data, cal):
    # Against the truth's pose per epoch. Pitch and roll come from gravity with 0.3 mg noise
    # (σ ≈ 0.017°): within 0.1°. Azimuth also takes the levelling error, amplified by
    # tan(dip) ≈ 2.2, and the field noise: within 0.25°. Raw, the 1–3° misalignments dominate:
    # the corrected median azimuth error is at least ten times smaller.
    log = hddcal.read_log(data / "paper-unit.tracking.csv")
    true = truth("paper-unit.tracking.truth.json")

    def errors(calibration):
        s = hddcal.survey(log["readings"], calibration)
        def wrap(d):
            return np.abs((np.asarray(d) + 180.0) % 360.0 - 180.0)
        return (wrap(s["azimuth_deg"] - [t["azimuth_deg"] for t in true]),
                np.abs(s["pitch_deg"] - [t["pitch_deg"] for t in true]),
                wrap(s["roll_deg"] - [t["roll_deg"] for t in true]), s)

    az, pitch, roll, s = errors(cal)
    assert pitch.max() < 0.1 and roll.max() < 0.1 and az.max() < 0.25
    assert s["azimuth_per_mag_deg"].shape == (len(true), 2)
    raw_az = errors(None)[0]
    assert np.median(az) * 10 < np.median(raw_az)


def test_survey_recording_quality_checks(data, cal):
    # The calibration's own procedure against the field and gravity it estimated: every
    # station passes the usual limits (300 nT, 0.25°, 2.5 mg); gravity within 1 mg of g.
    rec = hddcal.read_procedure(data / "paper-unit.procedure.csv")
    s = hddcal.survey(rec, cal)
    assert s["pass"].dtype == bool and s["pass"].all()
    assert np.max(np.abs(s["dg_mg"])) < 1.0
    # Without a calibration or references there is nothing to check against: NaN, and pass.
    raw = hddcal.survey(rec)
    assert np.isnan(raw["db_nT"]).all() and raw["pass"].all()


def test_dipole_field_axis_and_equator():
    # B = μ0/4π (3(m·r̂)r̂ − m)/r³, μ0/4π = 100 nT·m/A: 2·100·m/r³ on the axis, −100·m/r³ across.
    m, r = 2000.0, 10.0
    np.testing.assert_allclose(hddcal.dipole_field([0, 0, m], [0, 0, r]), [0, 0, 2 * 100 * m / r**3], atol=1e-12)
    np.testing.assert_allclose(hddcal.dipole_field([0, 0, m], [r, 0, 0]), [0, 0, -100 * m / r**3], atol=1e-12)


def test_survey_sigma_on_the_shared_stations(data, cal):
    # The shared stations (independent simulator, 0.3 mg and 8 nT): the stated σ covers the
    # error against the truth: RMS of error/σ within 0.6–1.4 for 20 draws (sampling 1σ ≈ 0.16)
    # per angle. Without a calibration and without a given noise there is no σ (NaN); a given
    # noise replaces the calibration's estimate.
    log = hddcal.read_log(data / "paper-unit.stations.csv")
    true = truth("paper-unit.stations.truth.json")["stations"]
    s = hddcal.survey(log["readings"], cal)
    def wrap(d):
        return (np.asarray(d) + 180.0) % 360.0 - 180.0
    for key, sigma in (("azimuth_deg", "sigma_azimuth_deg"), ("inclination_deg", "sigma_inclination_deg")):
        z = wrap(s[key] - [t[key] for t in true]) / s[sigma]
        assert 0.6 < np.sqrt(np.mean(z ** 2)) < 1.4, (key, z)
    # The drilling inclination is 90° + pitch (formats.md): from the downward vertical.
    np.testing.assert_allclose(s["inclination_deg"], 90.0 + s["pitch_deg"], atol=1e-12)
    assert np.isnan(hddcal.survey(log["readings"])["sigma_azimuth_deg"]).all()
    noise_only = hddcal.survey(log["readings"], cal, acc_sigma_mg=0.3, mag_sigma_nT=8.0)
    assert (noise_only["sigma_azimuth_deg"] > 0).all()


def test_track_log_shared_examples(data, cal):
    # Every epoch of the shared raw logs located; at 25–40 m the median error ≤ 0.2 m
    # (sync) and ≤ 0.3 m (async); each fix with a symmetric positive-definite covariance whose
    # diagonal is sigma_N².
    for name, kw in (("paper-unit.tracklog", {}), ("paper-unit.tracklog-async", {"coil_frequency_hz": 2.0})):
        fix = hddcal.track_log(data / f"{name}.csv", cal, **kw)
        true = truth(f"{name}.truth.json")["epochs"]
        assert len(fix["epoch"]) == len(true)
        r = np.array([[t["north_m"], t["east_m"], t["down_m"]] for t in true])
        rng = np.array([t["distance_m"] for t in true])
        err = np.linalg.norm(fix["position_N"] - r, axis=1)
        far = (rng >= 25) & (rng <= 40)
        assert np.median(err[far]) <= (0.2 if not kw else 0.3), name
        c = fix["covariance_N"]
        np.testing.assert_allclose(c, np.transpose(c, (0, 2, 1)), atol=1e-15)
        assert np.all(np.linalg.eigvalsh(c) > 0)
        np.testing.assert_allclose(np.sqrt(np.diagonal(c, axis1=1, axis2=2)), fix["sigma_N"], rtol=1e-12)


def _rot(axis, a):
    c, s = np.cos(a), np.sin(a)
    m = {0: [[1, 0, 0], [0, c, s], [0, -s, c]], 1: [[c, 0, -s], [0, 1, 0], [s, 0, c]], 2: [[c, s, 0], [-s, c, 0], [0, 0, 1]]}
    return np.array(m[axis])  # passive: f_H = T f_N (conventions.md)


def test_survey_interference_correction():
    # A run heading magnetic East, nose from −12° through level to +10°, random roll; one pole
    # behind the unit (BHA of interference.md) of 1800 nT·m²: 200 nT at mag1 (3 m), 450 nT at mag2
    # (2 m), each reading with 10 nT and 0.3 mg of noise. The dual estimate finds the pole, the
    # corrected azimuths lie within 3σ of the truth; uncorrected they are off by ~1°.
    rng = np.random.default_rng(4)
    F, I = 50000.0, np.radians(65.0)
    field_N = F * np.array([np.cos(I), 0.0, np.sin(I)])
    pitch = np.radians(np.concatenate([np.full(10, -12.0), np.linspace(-12, 0, 15), np.zeros(60),
                                       np.linspace(0, 10, 15), np.full(10, 10.0)]))
    n = len(pitch)
    az, roll = np.full(n, np.radians(90.0)), rng.uniform(-np.pi, np.pi, n)
    delta = {1: np.array([1800 / 9.0, 0, 0]), 2: np.array([1800 / 4.0, 0, 0])}
    readings = np.zeros((n, 3, 3))
    for i in range(n):
        C = _rot(0, roll[i]) @ _rot(1, pitch[i]) @ _rot(2, az[i])
        readings[i, 0] = C @ [0, 0, 1000.0] + rng.normal(0, 0.3, 3)
        for k in (1, 2):
            readings[i, k] = C @ field_N + delta[k] + rng.normal(0, 10.0, 3)
    bha = {"mag_positions_m": {"mag1": 0.5, "mag2": -0.5}, "steel_behind_m": -2.5}
    s = hddcal.survey(readings, interference="dual", bha=bha, acc_sigma_mg=0.3, mag_sigma_nT=10.0)
    est = s["interference"]
    pole = next(t for t in est["terms"] if t["name"] == "pole behind")
    assert pole["determined"] and abs(pole["value"] - 1800) <= 4 * pole["sigma"]
    err = (s["azimuth_deg"] - 90.0 + 180) % 360 - 180
    assert np.mean(np.abs(err) <= 2 * s["sigma_azimuth_deg"]) >= 0.88
    assert np.all(np.abs(err) <= 4 * s["sigma_azimuth_deg"])
    unc = (s["azimuth_uncorrected_deg"] - 90.0 + 180) % 360 - 180
    assert np.sqrt(np.mean(unc**2)) > 0.5 and np.sqrt(np.mean(err**2)) < 0.1
    assert hddcal.survey(readings)["interference"] is None
    with pytest.raises(hddcal.ArgumentError, match="the site's reference") as e:
        hddcal.survey(readings, interference="msa", bha=bha)  # msa needs a reference
    assert "--" not in str(e.value)  # the library names its parameter, not the CLI's flag
    # The same readings seen through a mag1 turned 3° about the housing's x axis (another
    # unit's calibration): 2600 nT of misfit, 260σ of the noise given. An exception, not a
    # dead interpreter.
    askew = readings.copy()
    askew[:, 1] = askew[:, 1] @ _rot(0, np.radians(3.0)).T
    with pytest.raises(hddcal.InconsistentError, match="mag1 median residual"):
        hddcal.survey(askew, interference="dual", bha=bha, acc_sigma_mg=0.3, mag_sigma_nT=10.0)
