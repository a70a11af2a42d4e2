"""The Python interface against the CLI (JSON round trips), its errors, and its type stubs."""
import ast
import inspect
import json
import pathlib
import subprocess

import numpy as np
import pytest

import hddcal

ANGLES = ("azimuth", "pitch", "roll")


def run(*args):
    return subprocess.run([str(a) for a in args], capture_output=True, text=True)


def test_cli_json_round_trip(data, cli, tmp_path):
    # The CLI's calibration file loads into the same dict Python computes, and a dict Python
    # writes is read back by the CLI (survey with it gives the same numbers as Python's survey).
    proc = data / "paper-unit.procedure.csv"
    out = tmp_path / "cal.json"
    r = run(cli, "calibrate", proc, "-o", out, "-q")
    assert r.returncode == 0, r.stderr
    from_cli = hddcal.load_calibration(out)
    ours = hddcal.calibrate(hddcal.read_procedure(proc))
    for name, s in ours["sensors"].items():
        for a in ANGLES:
            assert from_cli["sensors"][name]["misalignment_deg"][a] == pytest.approx(s["misalignment_deg"][a], abs=1e-9)
        np.testing.assert_allclose(from_cli["sensors"][name]["offset"], s["offset"], atol=1e-6)
    mine = tmp_path / "mine.json"
    mine.write_text(json.dumps(ours))
    surv = tmp_path / "survey.csv"
    r = run(cli, "survey", proc, "--calibration", mine, "-o", surv)
    assert r.returncode == 0, r.stderr
    rows = np.genfromtxt(surv, delimiter=",", names=True, dtype=None, encoding="utf-8")
    s = hddcal.survey(hddcal.read_procedure(proc), mine)
    np.testing.assert_allclose(rows["azimuth_deg"], s["azimuth_deg"], atol=1e-4)  # CSV has 4 decimals
    np.testing.assert_allclose(rows["pitch_deg"], s["pitch_deg"], atol=1e-4)


def test_written_recording_reads_back_in_the_cli(cli, tmp_path):
    rec, _ = hddcal.simulate("random", 3)
    path = tmp_path / "sim.csv"
    hddcal.write_procedure(rec, path)
    again = hddcal.read_procedure(path)
    np.testing.assert_allclose(again.readings, rec.readings, atol=1e-3)  # CSV rounding (formats.md)
    assert again.rotation == rec.rotation
    r = run(cli, "calibrate", path, "-o", tmp_path / "cal.json", "-q")
    assert r.returncode == 0, r.stderr


def test_input_error_names_file_line_column(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("rotation,step,angle_deg,acc_x,acc_y,acc_z,mag1_x,mag1_y,mag1_z\nroll,0,0,1,2,x,4,5,6\n")
    with pytest.raises(hddcal.InputError) as e:
        hddcal.read_procedure(bad)
    # 'x' is the 14th character of line 2 (columns count characters, 1-based).
    assert e.value.file == str(bad) and e.value.line == 2 and e.value.column == 14
    assert str(e.value).startswith(f"{bad}:2:14: ") and "acc_z" in e.value.message
    assert isinstance(e.value, hddcal.Error) and isinstance(e.value, RuntimeError)
    with pytest.raises(hddcal.InputError):
        hddcal.read_procedure(tmp_path / "missing.csv")


def test_observability_and_argument_errors(data):
    rec = hddcal.read_procedure(data / "paper-unit.procedure.csv")
    roll = np.array(rec.rotation) == "roll"
    only_roll = hddcal.Recording(rec.triads, [r for r in rec.rotation if r == "roll"], rec.readings[roll])
    with pytest.raises(hddcal.ObservabilityError, match="azimuth"):
        hddcal.calibrate(only_roll)
    with pytest.raises(hddcal.ArgumentError, match="method"):
        hddcal.calibrate(rec, "linear")
    with pytest.raises(hddcal.ArgumentError, match="shape"):
        hddcal.Recording(["acc", "mag1"], ["roll"], np.zeros((1, 3, 3)))
    with pytest.raises(hddcal.ArgumentError, match="rotation"):
        hddcal.Recording(["acc", "mag1"], ["spin"], np.zeros((1, 2, 3)))
    with pytest.raises(hddcal.ArgumentError):
        hddcal.correct(hddcal.calibrate(rec), "mag9", np.zeros(3))
    with pytest.raises(hddcal.InputError):
        hddcal.survey(rec, {"format": "something else"})
    # A non-finite reading is refused before any solver sees it, naming the step and triad.
    r = rec.readings.copy()
    r[3, 1, 0] = np.nan
    for method in ("ml", "paper"):
        with pytest.raises(hddcal.ArgumentError, match="step 3 .*mag1"):
            hddcal.calibrate(hddcal.Recording(rec.triads, rec.rotation, r), method)


def stub_functions():
    tree = ast.parse((pathlib.Path(hddcal.__file__).parent / "__init__.pyi").read_text())
    return {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}


def native_signature(fn):
    """Parameter names and default texts from pybind11's signature line."""
    first = fn.__doc__.splitlines()[0]
    params = first[first.index("(") + 1:first.rindex(") ->")]
    out = []
    for p in [p.strip() for p in params.split(", ") if p.strip()]:
        if p == "*":
            continue
        name, _, rest = p.partition(":")
        default = rest.split(" = ")[1] if " = " in rest else None
        out.append((name.strip(), default))
    return out


def test_type_stubs_match_the_module():
    # Every public name is stubbed, and each stubbed function has the module's parameters and
    # defaults, in order (the stubs are written by hand; this keeps them honest).
    stubs = stub_functions()
    funcs = [n for n in hddcal.__all__ if callable(getattr(hddcal, n)) and not inspect.isclass(getattr(hddcal, n))]
    assert sorted(funcs) == sorted(stubs)
    for name in funcs:
        native = native_signature(getattr(hddcal, name))
        node = stubs[name]
        args = node.args.args + node.args.kwonlyargs
        defaults = [None] * (len(node.args.args) - len(node.args.defaults)) + node.args.defaults + node.args.kw_defaults
        stubbed = [(a.arg, None if d is None else ast.literal_eval(d)) for a, d in zip(args, defaults)]
        assert [n for n, _ in stubbed] == [n for n, _ in native], name
        for (n, d), (_, nd) in zip(stubbed, native):
            if nd is None:
                assert d is None, (name, n)
            elif nd != "None":
                assert d == ast.literal_eval(nd), (name, n, d, nd)
            else:
                assert d is None, (name, n)
    tree = ast.parse((pathlib.Path(hddcal.__file__).parent / "__init__.pyi").read_text())
    classes = {n.name for n in tree.body if isinstance(n, ast.ClassDef)}
    assert {n for n in hddcal.__all__ if inspect.isclass(getattr(hddcal, n))} == classes


def test_docstrings_state_units():
    for name in ("calibrate", "simulate", "survey", "track", "correct", "dipole_field", "read_log"):
        doc = getattr(hddcal, name).__doc__
        assert any(u in doc for u in ("deg", "nT", "mg", " m")), name
