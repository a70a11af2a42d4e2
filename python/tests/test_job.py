"""hddcal.job on a simulated job of raw recordings (hddcal.simulate_job) against its truth."""
import json

import numpy as np
import pytest

import hddcal


def test_job_fuses_the_path_against_the_truth(tmp_path):
    sim = hddcal.simulate_job(tmp_path / "job", seed=31, poles=1)
    r = hddcal.job(sim["job"], tmp_path / "out")
    truth = sim["truth_position_N"]
    assert r["position_N"].shape == truth.shape
    fused = np.hypot(*(r["position_N"] - truth)[:, :2].T)
    survey = np.hypot(*(r["survey_position_N"] - truth)[:, :2].T)
    # The job's acceptance (docs/results.md): median ≤ 0.05 m, the survey alone metres off.
    assert np.median(fused) <= 0.05
    assert np.median(survey) > 10 * np.median(fused)
    assert all(c["used"] for c in r["coils"])
    assert abs(r["declination_deg"] - json.load(open(tmp_path / "out" / "reference.json"))["Declination (deg)"]) < 1e-9
    for name in ("calibration.json", "reference.json", "survey.csv", "fixes.csv", "model.csv", "path.csv", "job.log"):
        assert (tmp_path / "out" / name).stat().st_size > 0
    assert r["log"] == (tmp_path / "out" / "job.log").read_text().splitlines()


def test_job_refuses_a_bad_job_with_a_typed_error(tmp_path):
    sim = hddcal.simulate_job(tmp_path / "job", seed=32, poles=0)
    j = json.load(open(sim["job"]))
    j["coils"][0]["log"] = "missing.tracklog.csv"
    (tmp_path / "job" / "bad.json").write_text(json.dumps(j))
    with pytest.raises(hddcal.InputError, match="missing.tracklog.csv"):
        hddcal.job(tmp_path / "job" / "bad.json", tmp_path / "out")
    assert not (tmp_path / "out").exists()
    with pytest.raises(hddcal.ArgumentError, match="ml or paper"):
        hddcal.job(sim["job"], method="fast")


def test_job_out_dir_holds_only_this_runs_files_and_never_an_input(tmp_path):
    # The one OUT_DIR writer of the CLI and Python: an earlier run's report.html and
    # interference.json that this run does not write are gone; an OUT_DIR whose files would be
    # one of the job's inputs is refused before any work, the input left as it was.
    sim = hddcal.simulate_job(tmp_path / "job", seed=33, poles=0)
    out = tmp_path / "out"
    hddcal.job(sim["job"], out, report=True)
    assert (out / "report.html").exists() and (out / "interference.json").exists()
    j = json.load(open(sim["job"]))
    j["interference"] = "off"
    (tmp_path / "job" / "off.json").write_text(json.dumps(j))
    hddcal.job(tmp_path / "job" / "off.json", out)
    assert not (out / "report.html").exists() and not (out / "interference.json").exists()
    assert (out / "path.csv").stat().st_size > 0
    j = json.load(open(sim["job"]))
    j["procedure"], j["calibration"] = None, "../out/calibration.json"
    (tmp_path / "job" / "own.json").write_text(json.dumps(j))
    before = (out / "calibration.json").read_bytes()
    with pytest.raises(hddcal.InputError, match="would overwrite the input"):
        hddcal.job(tmp_path / "job" / "own.json", out)
    assert (out / "calibration.json").read_bytes() == before
