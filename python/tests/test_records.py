"""hddcal.records: a unit's calibration history stored, listed and compared from Python."""
import pytest

import hddcal


def test_records_store_list_and_diff(tmp_path):
    # Two procedures of one simulated unit (the same recording twice: no change) and one of
    # another unit stored under the same serial number (every offset differs: a change).
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    hddcal.write_procedure(hddcal.simulate(preset="random", seed=5)[0], a)
    hddcal.write_procedure(hddcal.simulate(preset="random", seed=6)[0], b)
    ca, cb = hddcal.calibrate(str(a)), hddcal.calibrate(str(b))
    r = hddcal.records(tmp_path / "db.sqlite")
    ids = [r.store(ca, unit="SN1", procedure=a, date="2026-01-01"),
           r.store(ca, unit="SN1", procedure=a, date="2026-02-01"),
           r.store(cb, unit="SN1", procedure=b, date="2026-03-01")]
    assert ids == [1, 2, 3]
    listed = r.list("SN1")
    assert [x["id"] for x in listed] == ids and listed[1]["date"] == "2026-02-01"
    assert listed[0]["procedure_sha256"] == listed[1]["procedure_sha256"] != listed[2]["procedure_sha256"]
    d = r.diff("SN1")
    assert d["unit"] == "SN1" and [(p["from"], p["to"]) for p in d["pairs"]] == [(1, 2), (2, 3)]
    assert d["pairs"][0]["significant"] == []
    assert any(s["parameter"].startswith("mag1 offset") for s in d["pairs"][1]["significant"])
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
