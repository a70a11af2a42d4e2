"""hddcal.records: a unit's calibration history stored, listed and compared from Python."""
import pytest

import hddcal


def test_records_store_list_and_diff(tmp_path):
    # One simulated unit (unit_seed) calibrated twice, each procedure its own draws, then with
    # mag1 pitched 0.2° (turn): no change, then that change alone, within 5σ of 0.2°.
    procs = [tmp_path / f"p{i}.csv" for i in range(3)]
    for i, p in enumerate(procs):
        rec, _ = hddcal.simulate("random", seed=i + 1, unit_seed=5, turn={"mag1": (0.0, 0.2, 0.0)} if i == 2 else {})
        hddcal.write_procedure(rec, p)
    r = hddcal.records(tmp_path / "db.sqlite")
    ids = [r.store(hddcal.calibrate(str(p)), unit="SN1", procedure=p, date=f"2026-0{i + 1}-01") for i, p in enumerate(procs)]
    assert ids == [1, 2, 3]
    listed = r.list("SN1")
    assert [x["id"] for x in listed] == ids and listed[1]["date"] == "2026-02-01"
    assert len({x["procedure_sha256"] for x in listed}) == 3
    d = r.diff("SN1")
    assert d["unit"] == "SN1" and [(p["from"], p["to"]) for p in d["pairs"]] == [(1, 2), (2, 3)]
    assert d["pairs"][0]["significant"] == []
    s = d["pairs"][1]["significant"]
    assert [x["parameter"] for x in s] == ["mag1 pitch"]
    assert abs(s[0]["change"] - 0.2) < 5 * s[0]["sigma"]
    # From a date on: only the second pair.
    assert len(r.diff("SN1", from_date="2026-02-01")["pairs"]) == 1
    # Opened again without create: the same records.
    assert len(hddcal.records(tmp_path / "db.sqlite", create=False).list()) == 3


def test_records_refuse_a_foreign_file(tmp_path):
    p = tmp_path / "foreign.sqlite"
    p.write_text("not a database\n")
    with pytest.raises(hddcal.InputError, match="not an SQLite database"):
        hddcal.records(p)
    assert p.read_text() == "not a database\n"
