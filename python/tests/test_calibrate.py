"""Calibration from Python against the shared examples' ground truth and the simulator."""
import numpy as np
import pytest

import hddcal
from conftest import truth

ANGLES = ("azimuth", "pitch", "roll")


def angle_errors(cal, true):
    """Largest |estimated − true| misalignment angle (deg) over the triads of the truth."""
    worst = 0.0
    for name, sensor in cal["sensors"].items():
        for a in ANGLES:
            worst = max(worst, abs(sensor["misalignment_deg"][a] - true[name][a]))
    return worst


@pytest.mark.parametrize("example", ["paper-unit", "unit-b"])
def test_ml_matches_shared_truth(data, example):
    # Tolerance 0.02°: ten times the paper's 0.2°; the same bound as the C++ suite.
    rec = hddcal.read_procedure(data / f"{example}.procedure.csv")
    cal = hddcal.calibrate(rec)
    assert cal["format"] == "hddcal.calibration.v1" and cal["method"] == "ml"
    assert angle_errors(cal, truth(f"{example}.truth.json")) < 0.02


def test_paper_method_matches_shared_truth(data):
    # The paper reaches 0.2° (Zikmund & Včelák, Table 1 discussion).
    cal = hddcal.calibrate(hddcal.read_procedure(data / "paper-unit.procedure.csv"), "paper")
    assert cal["method"] == "paper"
    assert angle_errors(cal, truth("paper-unit.truth.json")) < 0.2


def test_recording_arrays(data):
    rec = hddcal.read_procedure(data / "paper-unit.procedure.csv")
    n = len(rec)
    assert rec.triads == ["acc", "mag1", "mag2"] and rec.units == ["mg", "nT", "nT"]
    assert rec.readings.shape == (n, 3, 3) and rec.readings.dtype == np.float64
    assert rec.rotation.count("roll") == 24 and rec.rotation.count("azimuth") == 24
    # Physics: the accelerometer reads gravity, |acc| ≈ 1000 mg within offsets of ~20 mg.
    assert np.all(np.abs(np.linalg.norm(rec.readings[:, 0], axis=1) - 1000.0) < 60.0)
    # The nominal angles of a 24-step turn are multiples of 15°.
    roll = np.array(rec.rotation) == "roll"
    np.testing.assert_allclose(rec.nominal_deg[roll], 15.0 * np.arange(24), atol=1e-9)


def test_recording_built_from_arrays_round_trips(data):
    # Rebuilding a recording from its own arrays gives the same calibration (to rounding).
    rec = hddcal.read_procedure(data / "paper-unit.procedure.csv")
    copy = hddcal.Recording(rec.triads, rec.rotation, rec.readings, nominal_deg=rec.nominal_deg)
    np.testing.assert_array_equal(copy.readings, rec.readings)
    a, b = hddcal.calibrate(rec), hddcal.calibrate(copy)
    for name in rec.triads:
        for k in ANGLES:
            assert a["sensors"][name]["misalignment_deg"][k] == pytest.approx(
                b["sensors"][name]["misalignment_deg"][k], abs=1e-9)


def test_simulated_noise_free_recovers_truth():
    # Without noise every parameter is determined exactly: agreement to 1e-6°.
    rec, true = hddcal.simulate("random", 7, acc_noise_mg=0.0, mag_noise_nT=0.0, gradient_nT=0.0, drift_nT=0.0)
    cal = hddcal.calibrate(rec, acc_sigma_mg=0.3, mag_sigma_nT=10.0)
    assert angle_errors(cal, true) < 1e-6


def test_simulated_errors_within_reported_sigma():
    # At the paper's conditions the error of each angle must lie within 4σ of its reported σ
    # (the ml σ matches the Cramér–Rao bound, docs/results.md); 27 angles over 3 seeds.
    for seed in (1, 2, 3):
        rec, true = hddcal.simulate("paper", seed)
        cal = hddcal.calibrate(rec)
        for name, s in cal["sensors"].items():
            for a in ANGLES:
                err = s["misalignment_deg"][a] - true[name][a]
                assert abs(err) < 4.0 * s["sigma_deg"][a], (seed, name, a, err)


def test_correct_levels_the_roll_turn(data):
    # Physics: in a level roll turn about the housing axis x, gravity's x component in H is
    # constant (≈ 0, the axis is level) while the raw sensor x sees the pitch misalignment
    # as a sinusoid. After correction its spread drops to the noise (0.3 mg).
    rec = hddcal.read_procedure(data / "paper-unit.procedure.csv")
    cal = hddcal.calibrate(rec)
    roll = np.array(rec.rotation) == "roll"
    raw = rec.readings[roll, 0, :]
    f_H = hddcal.correct(cal, "acc", raw)
    assert f_H.shape == raw.shape
    assert np.std(raw[:, 0]) > 1.0
    assert np.std(f_H[:, 0]) < 1.0
    # |f_H| = |m − o|: the correction is a rotation after the offset.
    offset = np.array(cal["sensors"]["acc"]["offset"])
    np.testing.assert_allclose(np.linalg.norm(f_H, axis=1), np.linalg.norm(raw - offset, axis=1), rtol=1e-12)
    np.testing.assert_allclose(hddcal.correct(cal, "acc", raw[0]), f_H[0], rtol=1e-12)


def test_real_sap6_recording_general_model(data):
    # tests/data/sap6/README.md (sap6): scatter + two roll groups, no azimuth turn. The general model
    # with scalar calibration; the peer's linear calibration reaches a pointing spread of
    # 0.724° on HC (sap6/README.md): within a roll group the corrected pointing must agree
    # better than that. Computed here from hddcal.survey as the README defines it.
    rec = hddcal.read_procedure(data / "sap6" / "HC.procedure.csv")
    cal = hddcal.calibrate(rec)
    assert cal["model"] == "general" and cal["roll_reference"] == "accelerometer"
    assert "scalar" in cal["sensors"]["mag1"]
    s = hddcal.survey(rec, cal)
    az, pitch = np.radians(s["azimuth_deg"]), np.radians(s["pitch_deg"])
    x = np.stack([np.cos(pitch) * np.cos(az), np.cos(pitch) * np.sin(az), -np.sin(pitch)], axis=1)
    groups = np.array(rec.group)
    roll = np.array(rec.rotation) == "roll"
    spreads = [np.degrees(np.linalg.norm(np.std(x[roll & (groups == g)], axis=0, ddof=1))) for g in ("A", "B")]
    assert np.mean(spreads) < 0.724


def test_sap6_nonlinear_terms_and_correct(data):
    # On the real recording CF the cross-validation gives the accelerometer Legendre
    # terms (sap6.sh); the dict carries them, correct() applies them (against the formula of
    # docs/model.md, to 1e-9 mg), and "off" gives the linear fit without them.
    rec = hddcal.read_procedure(data / "sap6" / "CF.procedure.csv")
    cal = hddcal.calibrate(rec)
    nl = cal["sensors"]["acc"]["nonlinearity"]
    assert nl["degree"] >= 2 and "nonlinearity" not in cal["sensors"]["mag1"]
    m = rec.readings[0, 0]
    acc = cal["sensors"]["acc"]
    v = m - np.array(acc["offset"])
    legendre = [lambda x: (3 * x**2 - 1) / 2, lambda x: (5 * x**3 - 3 * x) / 2, lambda x: (35 * x**4 - 30 * x**2 + 3) / 8]
    s = nl["scale"]
    u = v + np.array([s * sum(nl["coefficients"][i][n] * legendre[n](v[i] / s) for n in range(3)) for i in range(3)])
    np.testing.assert_allclose(hddcal.correct(cal, "acc", m), np.array(acc["correction_matrix"]) @ u, atol=1e-9)
    linear = hddcal.calibrate(rec, nonlinear="off")
    assert "nonlinearity" not in linear["sensors"]["acc"]
    fixed = hddcal.calibrate(rec, nonlinear={"acc": 2})
    assert fixed["sensors"]["acc"]["nonlinearity"]["degree"] == 2


def test_sap6_cross_coupling_and_correct(data):
    # On JG the cross-validation gives the accelerometer Legendre terms and a
    # cross-coupling with partners y, z, x (sap6.sh); correct() applies both, against the
    # formula of docs/model.md written out here (to 1e-9 mg); terms fixed as "2+xz" come back
    # with those partners.
    rec = hddcal.read_procedure(data / "sap6" / "JG.procedure.csv")
    cal = hddcal.calibrate(rec)
    nl = cal["sensors"]["acc"]["nonlinearity"]
    assert nl["cross_coupling"]["partner"] == ["y", "z", "x"]
    acc = cal["sensors"]["acc"]
    legendre = [lambda x: (3 * x**2 - 1) / 2, lambda x: (5 * x**3 - 3 * x) / 2, lambda x: (35 * x**4 - 30 * x**2 + 3) / 8]
    s, e, p = nl["scale"], nl["cross_coupling"]["coefficients"], [1, 2, 0]
    for m in rec.readings[:4, 0]:
        x = (m - np.array(acc["offset"])) / s
        u = s * x + np.array([s * sum(nl["coefficients"][i][n] * legendre[n](x[i]) for n in range(nl["degree"] - 1))
                              + s * e[i] * x[i] * x[p[i]] for i in range(3)])
        np.testing.assert_allclose(hddcal.correct(cal, "acc", m), np.array(acc["correction_matrix"]) @ u, atol=1e-9)
    fixed = hddcal.calibrate(rec, nonlinear={"acc": "2+xz", "mag1": 1})
    assert fixed["sensors"]["acc"]["nonlinearity"]["degree"] == 2
    assert fixed["sensors"]["acc"]["nonlinearity"]["cross_coupling"]["partner"] == ["z", "x", "y"]
    assert "nonlinearity" not in fixed["sensors"]["mag1"]


def test_calibrate_takes_a_path(data):
    # A path is taken wherever the CLI takes a file: the same calibration as from the
    # Recording read from it (within 1e-6°: each solve ends at its tolerance).
    p = data / "paper-unit.procedure.csv"
    a, b = hddcal.calibrate(p), hddcal.calibrate(hddcal.read_procedure(p))
    assert a["sensors"].keys() == b["sensors"].keys()
    for name in a["sensors"]:
        for angle in ANGLES:
            assert abs(a["sensors"][name]["misalignment_deg"][angle] - b["sensors"][name]["misalignment_deg"][angle]) < 1e-6
    with pytest.raises(hddcal.ArgumentError):
        hddcal.calibrate(42)
