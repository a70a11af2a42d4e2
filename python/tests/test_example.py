"""The example script of examples/python runs and writes its figure."""
import os
import pathlib
import subprocess
import sys

EXAMPLE = pathlib.Path(os.environ.get("HDDCAL_EXAMPLES", pathlib.Path(__file__).parents[2] / "examples")) / "python" / "calibrate_and_plot.py"


def test_example_calibrates_and_plots(data, tmp_path):
    out = tmp_path / "roll.png"
    r = subprocess.run([sys.executable, str(EXAMPLE), str(data / "paper-unit.procedure.csv"), "-o", str(out)],
                       capture_output=True, text=True, env={**os.environ, "MPLBACKEND": "Agg"})
    assert r.returncode == 0, r.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 20_000
    # The printed angles are the shared truth's within 0.02° (paper-unit mag1 pitch is 1.0°).
    line = next(l for l in r.stdout.splitlines() if l.startswith("mag1"))
    pitch = float(line.split("pitch")[1].split("±")[0])
    assert abs(pitch - 1.0) < 0.02
