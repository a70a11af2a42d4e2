#!/usr/bin/env bash
# A job stops on SIGTERM within 3 s while it calibrates (a procedure of 40,000 steps: seconds of
# solving), exit 143, no OUT_DIR. Timed in the optimized build; in the sanitizer build (several
# times slower, ASAN_OPTIONS set by the test command) only bounded, at 30 s.
set -eu
bin=$1
source "$(dirname "$0")/lib.sh"
cd "$tmp"
limit=3; [[ -n ${ASAN_OPTIONS:-} ]] && limit=30
"$bin" simulate --job j --seed 23 --job-poles 0 > /dev/null
/usr/bin/python3 - <<'PY'
import json
j = json.load(open("j/job.json"))
j["procedure"] = "big.procedure.csv"
json.dump(j, open("j/bigcal.json", "w"))
PY
# A job stops on SIGTERM within a few seconds while it calibrates (a procedure of 40,000 steps,
# seconds of solving): exit 143, no OUT_DIR.
"$bin" simulate -o j/big.procedure.csv --preset random --roll-steps 20000 --azimuth-steps 20000 --seed 3 > /dev/null
"$bin" job j/bigcal.json -o out-bigcal > /dev/null 2> err.txt & pid=$!
# Once the procedure has been read (opened, then closed again), the job is calibrating; where the
# open is missed under load, 2 s after the start it is calibrating all the same (the solve takes
# seconds).
opened=0 start=$SECONDS
while [ $((SECONDS - start)) -lt 2 ] || [ $opened = 1 ]; do
  if ls -l "/proc/$pid/fd" 2> /dev/null | grep -q big.procedure.csv; then opened=1; elif [ $opened = 1 ]; then break; fi
  sleep 0.01
done
sleep 0.3; t0=$(date +%s.%N); kill -TERM $pid 2> /dev/null || true
set +e; wait $pid; rc=$?; set -e
t1=$(date +%s.%N)
check "interrupted while calibrating: exit 143 (was $rc)" test "$rc" -eq 143
check "within $limit s of the signal" /usr/bin/python3 -c "import sys; sys.exit(0 if $t1 - $t0 < $limit else 1)"
check "no OUT_DIR" test ! -e out-bigcal
finish
