"""Temperature compensation through Python: calibrate(thermal=) and survey() at each
station's temperature give what the CLI gives, and the compensated stations' azimuth is as
accurate at 75 °C as at 25 °C (the truth of `hddcal simulate --thermal`)."""
import csv
import json
import subprocess

import numpy as np

import hddcal


def _simulate(cli, tmp_path):
    prefix = tmp_path / "u"
    subprocess.run([cli, "simulate", "--thermal", str(prefix), "--preset", "random", "--seed", "4"], check=True)
    return prefix


def test_thermal_calibration_and_survey_match_the_cli(cli, tmp_path):
    prefix = _simulate(cli, tmp_path)
    cal = hddcal.calibrate(f"{prefix}.procedure.csv", thermal=f"{prefix}.thermal.csv")
    assert cal["thermal"]["reference_c"] == 25.0
    assert any("thermal" in s for s in cal["sensors"].values())
    subprocess.run([cli, "calibrate", f"{prefix}.procedure.csv", "--thermal", f"{prefix}.thermal.csv", "-o",
                    str(tmp_path / "cal.json"), "-q"], check=True)
    cli_cal = json.loads((tmp_path / "cal.json").read_text())
    for name, s in cal["sensors"].items():
        # The same fit: the coefficients agree to the JSON's printing (17 digits).
        np.testing.assert_allclose(s["thermal"]["offset_per_c"], cli_cal["sensors"][name]["thermal"]["offset_per_c"],
                                   rtol=1e-12, atol=1e-15)
    subprocess.run([cli, "survey", f"{prefix}.stations.csv", "--calibration", str(tmp_path / "cal.json"), "-o",
                    str(tmp_path / "s.csv")], check=True)
    rows = list(csv.DictReader(open(tmp_path / "s.csv")))
    out = hddcal.survey(f"{prefix}.stations.csv", str(tmp_path / "cal.json"))
    # The CLI prints 4 decimals.
    np.testing.assert_allclose(out["azimuth_deg"], [float(r["azimuth_deg"]) for r in rows], atol=6e-5)
    assert set(out["thermal"]) == {"compensated"}
    assert [r["thermal"] for r in rows] == out["thermal"]


def test_compensated_azimuth_against_the_truth(cli, tmp_path):
    prefix = _simulate(cli, tmp_path)
    truth = json.loads(open(f"{prefix}.truth.json").read())["stations"]
    T = np.array([s["temperature_c"] for s in truth])
    az_true = np.array([s["azimuth_deg"] for s in truth])
    err = {}
    for name, thermal in (("compensated", f"{prefix}.thermal.csv"), ("uncompensated", None)):
        cal = hddcal.calibrate(f"{prefix}.procedure.csv", thermal=thermal)
        out = hddcal.survey(f"{prefix}.stations.csv", cal)
        d = (out["azimuth_deg"] - az_true + 180) % 360 - 180
        err[name] = {t: float(np.sqrt(np.mean(d[T == t] ** 2))) for t in (25.0, 75.0)}
    # Compensated, 75 °C is within the goal of 1.3 × (25 °C) + 0.01° (plus 0.02°: one unit of 25 stations
    # per temperature, whose RMS scatters by ~15 %; the Monte Carlo in C++ holds the bound); uncompensated it is far
    # beyond (tenths of a degree: 3 nT/°C over 50 °C on a 20 µT horizontal field is 0.4°).
    assert err["compensated"][75.0] <= 1.3 * err["compensated"][25.0] + 0.01 + 0.02, err
    assert err["uncompensated"][75.0] > 2 * err["compensated"][75.0], err
