#!/usr/bin/env bash
# Installs hddcal into a prefix and builds examples/consumer against the installed package;
# where the build has the Python package, imports it from the prefix and calibrates with it.
set -eu
src=$1; build=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
cmake -S "$src/examples/consumer" -B "$tmp/consumer" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" >/dev/null
cmake --build "$tmp/consumer" >/dev/null
"$tmp/consumer/consumer" "$src/tests/data/paper-unit.procedure.csv"
"$tmp/prefix/bin/hddcal" --version
passed=1
python=$(sed -n 's/^Python_EXECUTABLE:[A-Z]*=//p' "$build/CMakeCache.txt")
if [[ -n "$python" && -d "$build/python/hddcal" ]]; then
  site=$(sed -n 's/^HDDCAL_PYTHON_INSTALL_DIR:[A-Z]*=//p' "$build/CMakeCache.txt")
  [[ "$site" = /* ]] || site="$tmp/prefix/$site"
  (cd "$tmp" && PYTHONPATH="$site" "$python" - "$src/tests/data/paper-unit.procedure.csv" "$tmp/prefix" <<'PY'
import sys, hddcal
assert hddcal.__file__.startswith(sys.argv[2]), hddcal.__file__   # imported from the prefix
cal = hddcal.calibrate(hddcal.read_procedure(sys.argv[1]))
pitch = cal["sensors"]["mag1"]["misalignment_deg"]["pitch"]
assert abs(pitch - 1.0) < 0.02, pitch                             # shared truth: 1.0°
print("python package imported from", hddcal.__file__)
PY
  )
  passed=2
fi
echo "$passed passed, 0 failed"
