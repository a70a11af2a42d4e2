#!/usr/bin/env bash
# Fuzzes every reader with libFuzzer under ASan + UBSan for a bounded time (default 5 s each,
# FUZZ_SECONDS to change): builds build-fuzz with clang, then runs each target on a copy of its
# corpus (tests/fuzz/corpus/NAME; the copy takes what the run finds, the repository is left as
# it is), as many at once as there are cores. Prints each run's executions; exits non-zero on the first crash, leak or UB report.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${FUZZ_SECONDS:-5}
targets=(procedure sensor_log calibration_json tracking_truth error_model bore_stations site_reference tracking_log
         segment_log geomagnetic_coefficients bha_json interference_json path_fixes interference as_built job_spec path_csv
         iaga2002)
# FUZZ_BUILD: a build directory configured with -DHDDCAL_FUZZ=ON already (scripts/test.sh's
# sanitizer build); without it build-fuzz is configured here.
build=${FUZZ_BUILD:-build-fuzz}
if [[ -z "${FUZZ_BUILD:-}" ]]; then
  CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DHDDCAL_FUZZ=ON \
    -DHDDCAL_BUILD_TESTS=OFF -DHDDCAL_BUILD_BENCHMARKS=OFF >/dev/null
fi
cmake --build "$build" -j "$(nproc)" --target "${targets[@]/#/fuzz_}"
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
# One target's run on a copy of its corpus; its log in $work/NAME.log, its status in $work/NAME.rc.
fuzz_one() {
  local t=$1
  cp -r "tests/fuzz/corpus/$t" "$work/$t"
  local rc=0
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$build/bin/fuzz_$t" -max_total_time="$seconds" -max_len=65536 -timeout=10 -rss_limit_mb=4096 \
    -print_final_stats=1 -artifact_prefix="$work/$t-" "$work/$t" >"$work/$t.log" 2>&1 || rc=$?
  echo "$rc" >"$work/$t.rc"
}
# As many targets at once as there are cores (FUZZ_JOBS to change).
parallel=${FUZZ_JOBS:-$(nproc)}
for t in "${targets[@]}"; do
  while (($(jobs -rp | wc -l) >= parallel)); do wait -n || true; done
  fuzz_one "$t" &
done
wait
passed=0
for t in "${targets[@]}"; do
  if [[ "$(cat "$work/$t.rc")" != 0 ]]; then
    tail -40 "$work/$t.log"
    echo "fuzz_$t: FAILED (artifacts above)"
    echo "$passed passed, $(( ${#targets[@]} - passed )) not passed"
    exit 1
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/$t.log")
  cov=$(grep -o 'cov: [0-9]*' "$work/$t.log" | tail -1)
  echo "fuzz_$t: $runs executions in ${seconds} s, $cov, corpus $(ls "$work/$t" | wc -l) inputs, no crash"
  passed=$((passed + 1))
done
echo "$passed passed, 0 failed"
