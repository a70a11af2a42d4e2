#!/usr/bin/env bash
# `pip install --no-build-isolation .` into a fresh virtual environment (Debian's python3 -m venv
# --system-site-packages: numpy from apt; --no-index: offline), the native module built through
# the project's CMake tree BUILD_DIR (setup.py, HDDCAL_CMAKE_BUILD_DIR). Then, from outside the
# source tree: `import hddcal` resolves to the installed package, and a calibration of a simulated
# unit recovers its angles (the paper's Table 1, within 0.05°).
set -eu
src=$1 build=$2
source "$(dirname "$0")/../cli/lib.sh"
/usr/bin/python3 -m venv --system-site-packages "$tmp/venv"
if HDDCAL_CMAKE_BUILD_DIR="$build" "$tmp/venv/bin/pip" install --no-build-isolation --no-index -q "$src" > "$tmp/pip.log" 2>&1; then
  ok "pip install --no-build-isolation ."
else
  cat "$tmp/pip.log"; ko "pip install"
fi
cd "$tmp"
"$tmp/venv/bin/python" - "$tmp/venv" <<'PY' && ok "import hddcal from the venv, outside the tree, and calibrate" || ko "import"
import pathlib, sys
import hddcal
where = pathlib.Path(hddcal.__file__).resolve()
assert pathlib.Path(sys.argv[1]).resolve() in where.parents, where
rec, truth = hddcal.simulate("paper", seed=2)
cal = hddcal.calibrate(rec)
# The simulator's truth is the paper's Table 1 unit: every angle within 0.05° of it.
for name, s in cal["sensors"].items():
    for k in ("azimuth", "pitch", "roll"):
        assert abs(s["misalignment_deg"][k] - truth[name][k]) < 0.05, (name, k, s["misalignment_deg"][k], truth[name][k])
print("installed at", where.parent, "version", hddcal.__version__)
PY
check "pip lists it" "$tmp/venv/bin/pip" show -q hddcal
finish
