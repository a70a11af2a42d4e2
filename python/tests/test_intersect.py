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


def test_separation_against_the_iscwsa_clearance_set(tmp_path, data):
    # ISCWSA's standard set of clearance scenarios (tests/data/iscwsa/clearance): the reference
    # well against well 04, and against its sidetrack from 900 m (kick_off), every SF within
    # 2 % + 0.01 of the set's.
    import csv
    wells, sf = {}, {}
    for r in csv.DictReader(open(data / "iscwsa" / "clearance" / "wells.csv")):
        wells.setdefault(r["well"], []).append(r)
    for r in csv.DictReader(open(data / "iscwsa" / "clearance" / "sf.csv")):
        sf.setdefault(r["offset_well"], []).append(float(r["separation_factor"]))

    def stations(name):
        p = tmp_path / (name.replace(" ", "") + ".csv")
        p.write_text("md,inclination_deg,azimuth_true_deg\n"
                     + "".join(f"{r['md']},{r['inclination_deg']},{r['azimuth_deg']}\n" for r in wells[name]))
        first = wells[name][0]
        tie = [float(first[k]) for k in ("md", "inclination_deg", "azimuth_deg", "north_m", "east_m", "tvd_m")]
        return p, tie

    ref_st, ref_tie = stations("Reference well")
    for name, kick in (("04 - well", None), ("10 - well", 900.0)):
        off_st, off_tie = stations(name)
        r = hddcal.separation(ref_st, off_st, data / "iscwsa" / "mwd-rev4.example-1.model.csv",
                              data / "iscwsa" / "clearance" / "reference.json", tie_on=ref_tie, tie_on_offset=off_tie,
                              kick_off=kick, radius_m=0.4572, radius_offset_m=0.3048)
        want = np.array(sf[name])
        at_stations = np.array([k == "station" for k in r["kind"]])
        got = r["separation_factor"][at_stations]
        assert got.shape == want.shape
        assert np.all(np.abs(got - want) <= 0.02 * np.abs(want) + 0.01), name
        # The minima between stations lie below the stations' least: the least reported is never above it.
        assert r["separation_factor"].min() <= got.min() + 1e-12


def test_separation_takes_written_paths_and_as_built_lines(tmp_path, data):
    # The same call as the CLI's: the reference well against well 04's stations, its survey-only
    # PATH.csv (the same SF to 1e-3) and its stations as an as-built line (within 0.25 m: chords).
    import csv
    wells = {}
    for r in csv.DictReader(open(data / "iscwsa" / "clearance" / "wells.csv")):
        wells.setdefault(r["well"], []).append(r)

    def stations(name):
        p = tmp_path / (name.replace(" ", "") + ".csv")
        p.write_text("md,inclination_deg,azimuth_true_deg\n"
                     + "".join(f"{r['md']},{r['inclination_deg']},{r['azimuth_deg']}\n" for r in wells[name]))
        first = wells[name][0]
        return p, [float(first[k]) for k in ("md", "inclination_deg", "azimuth_deg", "north_m", "east_m", "tvd_m")]

    model = data / "iscwsa" / "mwd-rev4.example-1.model.csv"
    ref_json = data / "iscwsa" / "clearance" / "reference.json"
    ref_st, ref_tie = stations("Reference well")
    off_st, off_tie = stations("04 - well")
    p = hddcal.path(off_st, model, ref_json, tie_on=off_tie)
    written = tmp_path / "p04.csv"
    rows = ["md,north_m,east_m,tvd_m,nn_m2,ee_m2,vv_m2,ne_m2,nv_m2,ev_m2,inclination_deg,azimuth_true_deg"]
    for w, x, c in zip(wells["04 - well"], p["position_N"], p["covariance_N"]):
        rows.append(",".join(str(v) for v in (w["md"], *x, c[0][0], c[1][1], c[2][2], c[0][1], c[0][2], c[1][2],
                                              w["inclination_deg"], w["azimuth_deg"])))
    written.write_text("\n".join(rows) + "\n")
    line = tmp_path / "line04.csv"
    line.write_text("north_m,east_m,tvd_m\n" + "".join(f"{w['north_m']},{w['east_m']},{w['tvd_m']}\n" for w in wells["04 - well"]))
    r = hddcal.separation(ref_st, off_st, model, ref_json, tie_on=ref_tie, tie_on_offset=off_tie,
                          offset_paths={"w04": written}, as_built={"main": line}, as_built_sigma_m=0.5)
    offset, kind = np.array(r["offset"]), np.array(r["kind"])
    at = lambda name: (offset == name) & (kind == "station")
    assert at("offset").sum() == at("w04").sum() == at("main").sum() == 100
    assert np.max(np.abs(r["separation_factor"][at("offset")] - r["separation_factor"][at("w04")])) < 1e-3
    assert np.max(np.abs(r["distance_m"][at("offset")] - r["distance_m"][at("main")])) < 0.25
    assert set(r["level"]) <= {"stop", "caution", "clear"}
