"""hddcal.path against the ISCWSA example well's diagnostics (tests/data/iscwsa) and closed forms."""
import csv
import math

import numpy as np
import pytest

import hddcal


@pytest.fixture(scope="module")
def cal():
    import conftest
    return hddcal.calibrate(hddcal.read_procedure(conftest.DATA / "paper-unit.procedure.csv"))


def test_path_matches_iscwsa_rev5_diagnostics(data):
    w = data / "iscwsa" / "mwd-rev5.example-1"
    p = hddcal.path(f"{w}.wellpath.csv", f"{w}.model.csv", f"{w}.reference.json")
    n = len(p["md_m"])
    assert p["position_N"].shape == (n, 3) and p["covariance_N"].shape == (n, 3, 3)
    checked = 0
    for r in csv.DictReader(open(f"{w}.validation.csv")):
        k = int(np.argmin(np.abs(p["md_m"] - float(r["md"]))))
        code = {"XCLA": "XCLL"}.get(r["source"], r["source"])
        c = p["covariance_N"][k] if code == "TOTAL" else p["sources"][code][k]
        for key, (i, j) in zip(("nn", "ee", "vv", "ne", "nv", "ev"), ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))):
            ref = float(r[key])
            assert abs(c[i, j] - ref) <= 0.01 * abs(ref) + 0.002, (r["md"], code, key)   # 1 % + 0.002 m²
            checked += 1
    assert checked == 36 * 4 * 6


def test_path_of_an_array_and_the_built_in_model(data):
    # A straight hold: positions are the course times the tangent; the built-in Rev5 model.
    ref = {"G (m/s2)": 9.81, "Btotal (nT)": 48300, "Dip (deg)": 65.6, "Declination (deg)": 5}
    st = np.array([[9.6 * k, 80.0, 120.0] for k in range(20)])
    p = hddcal.path(st, None, ref)
    t = np.array([math.sin(math.radians(80)) * math.cos(math.radians(120)),
                  math.sin(math.radians(80)) * math.sin(math.radians(120)), math.cos(math.radians(80))])
    np.testing.assert_allclose(p["position_N"], st[:, :1] * t, atol=1e-9)
    # The covariance is symmetric, positive semi-definite, and grows along the hole.
    c = p["covariance_N"]
    np.testing.assert_allclose(c, np.transpose(c, (0, 2, 1)), atol=1e-12)
    assert np.all(np.linalg.eigvalsh(c[1:]) > -1e-9)
    assert np.all(np.diff(p["ellipse_major_m"]) >= -1e-9)


def test_path_with_the_units_own_sensor_terms(data, cal):
    st = str(data / "hdd" / "crossing.stations.csv")
    ref = str(data / "hdd" / "reference.json")
    generic = hddcal.path(st, None, ref)
    own = hddcal.path(st, None, ref, calibration=cal)
    assert own["sources"]["MBZ"][-1][1, 1] < generic["sources"]["MBZ"][-1][1, 1]   # the calibration's σ ≪ 70 nT
    np.testing.assert_allclose(own["sources"]["AMIL"], generic["sources"]["AMIL"])  # kept from the base
    assert own["ellipse_major_m"][-1] <= generic["ellipse_major_m"][-1]


def test_bad_stations_raise_input_error(data, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("md,inclination_deg,azimuth_true_deg\n0,0,0\n0,1,0\n")
    with pytest.raises(hddcal.InputError, match="bad.csv:3:1"):
        hddcal.path(bad, None, str(data / "hdd" / "reference.json"))


def test_path_tie_on_and_plan():
    # A hold going down at 12° (inclination 78°) heading east from md 19.2. Without a
    # tie-on the first station is the origin; tied on at the entry (md 0 at (1, 2, 0.5) m) every
    # station is the entry plus md × tangent, TVD growing downwards. The same stations as the
    # plan, tied to the survey, deviate by nothing; the plan tied on 2 m deeper reads 2 m high.
    ref = {"G (m/s2)": 9.81, "Btotal (nT)": 48300, "Dip (deg)": 65.6, "Declination (deg)": 0}
    st = np.array([[19.2 + 9.6 * k, 78.0, 90.0] for k in range(10)])
    t = np.array([0.0, math.sin(math.radians(78)), math.cos(math.radians(78))])
    free = hddcal.path(st, None, ref)
    np.testing.assert_allclose(free["position_N"], (st[:, :1] - 19.2) * t, atol=1e-9)
    tied = hddcal.path(st, None, ref, tie_on=[0, 78, 90, 1, 2, 0.5], plan=st)
    np.testing.assert_allclose(tied["position_N"], [1, 2, 0.5] + st[:, :1] * t, atol=1e-9)
    np.testing.assert_allclose(tied["tvd_m"], 0.5 + st[:, 0] * t[2], atol=1e-9)
    assert np.all(np.diff(tied["tvd_m"]) > 0)  # going down
    np.testing.assert_allclose(tied["high_m"], 0.0, atol=1e-9)
    deeper = hddcal.path(st, None, ref, tie_on=[0, 78, 90, 1, 2, 0.5], plan=st, plan_tie_on=[19.2, 78, 90, 1, 2 + 19.2 * t[1], 2.5 + 19.2 * t[2]])
    # 2 m deeper along the vertical is 2 cos(12°) across the bore.
    np.testing.assert_allclose(deeper["high_m"], 2.0 * math.cos(math.radians(12)), atol=1e-6)
    with pytest.raises(hddcal.ArgumentError):
        hddcal.path(st, None, ref, tie_on=[30, 78, 90, 0, 0, 0])


def test_path_fused_with_coil_fixes_matches_the_cli(cli, tmp_path):
    """path(fixes=) on a simulated crossing (simulate --crossing): the fused positions are the
    CLI's PATH.csv to its printed precision, nearer the simulator's truth than the survey's, and
    every fix is used."""
    import subprocess
    prefix = tmp_path / "c"
    subprocess.run([cli, "simulate", "--crossing", str(prefix), "--seed", "5"], check=True, capture_output=True)
    tie = [0, 78, 90, 0, 0, 0]
    files = {k: f"{prefix}.{k}" for k in ("stations.csv", "model.csv", "reference.json", "fixes.csv", "truth.json")}
    out = tmp_path / "p.csv"
    subprocess.run([cli, "path", files["stations.csv"], "--model", files["model.csv"], "--reference",
                    files["reference.json"], "--tie-on", ",".join(map(str, tie)), "--fixes", files["fixes.csv"],
                    "-o", str(out)], check=True, capture_output=True)
    p = hddcal.path(files["stations.csv"], files["model.csv"], files["reference.json"], tie_on=tie,
                    fixes=files["fixes.csv"])
    rows = list(csv.DictReader(open(out)))
    cli_N = np.array([[float(r["north_m"]), float(r["east_m"]), float(r["tvd_m"])] for r in rows])
    assert np.abs(p["position_N"] - cli_N).max() <= 1e-4  # PATH.csv's 4 decimals
    import json
    truth = np.array([[s["north_m"], s["east_m"], s["tvd_m"]] for s in json.load(open(files["truth.json"]))["stations"]])
    fused = np.linalg.norm((p["position_N"] - truth)[:, :2], axis=1)
    survey = np.linalg.norm((p["survey_position_N"] - truth)[:, :2], axis=1)
    assert np.median(fused) <= 0.1 < np.median(survey)
    assert all(p["fixes"]["used"])
