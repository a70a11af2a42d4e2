"""hddcal.intersect on a simulated intersect (hddcal.simulate_intersect) against its truth."""
import numpy as np

import hddcal


def test_intersect_meets_the_truth_with_an_honest_region(tmp_path):
    x = str(tmp_path / "x")
    sim = hddcal.simulate_intersect(x, seed=9, length_m=1200.0, gap_m=15.0)
    r = hddcal.intersect(f"{x}.a.stations.csv", f"{x}.b.stations.csv", f"{x}.model.csv", f"{x}.reference.json",
                         tie_on_a=sim["tie_on_a"], tie_on_b=sim["tie_on_b"], ranging=f"{x}.ranging.csv")
    m = r["meeting"]
    e = m["b_minus_a"] - sim["b_minus_a_true"]
    # The acceptance's bounds (docs/intersect.md): within 0.3 m, inside the 99.9 % region (χ²₃ 16.3).
    assert np.linalg.norm(e) < 0.3
    assert e @ np.linalg.solve(m["covariance"], e) < 16.27
    assert np.linalg.norm(m["b_minus_a_survey_only"] - sim["b_minus_a_true"]) > 5 * np.linalg.norm(e)
    assert all(r["fixes"]["used"])
    assert r["a"]["position_N"].shape[1] == 3 and "survey_position_N" in r["b"]
    # A's frame: |(ahead, right, up)| is |B − A|.
    assert abs(np.hypot(np.hypot(m["ahead_m"], m["right_m"]), m["up_m"]) - np.linalg.norm(m["b_minus_a"])) < 1e-9
