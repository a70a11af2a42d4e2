#!/usr/bin/env bash
# The whole test suite, from a fresh clone: installs what is missing, builds (Release, then an
# AddressSanitizer + UBSan build), runs every test with CTest in both, then fuzzes the readers.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --test
jobs=$(nproc)
# Each stage's start, with the time since this script began: where a run's time goes.
stage() { echo "== $1 (at $SECONDS s)"; }

stage "Release build"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DHDDCAL_BUILD_PYTHON=ON >/dev/null
cmake --build build -j "$jobs"
stage "Release tests"
ctest --test-dir build --output-on-failure -j "$jobs"

# Sanitizers: the library, the CLI and the tests (benchmarks and the install test left out).
# gcc, as the Release build. (The seeded simulations now give the same samples under clang:
# the last unsequenced draws, Eigen::Vector3d(normal(σ), normal(σ), normal(σ)) in
# simulation.cpp, are drawn in gcc's order; a clang -O1 build passes every test. One clang
# build for the sanitizer tests and the fuzzers is the way to a shorter run: issue 23.)
# -O1 with line tables only (-g1) is what ASan needs for its stacks: the build costs a third of
# -O2 -g (general_model.cpp: 48 s against 140 s).
stage "ASan + UBSan build"
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
      -DHDDCAL_SANITIZE=ON -DHDDCAL_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build build-asan -j "$jobs"
stage "ASan + UBSan tests"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan --output-on-failure -j "$jobs" -E install_and_consume

# The readers fuzzed with libFuzzer under ASan + UBSan (clang: the library and the fuzz targets
# only), 15 s each, as many at once as there are cores (scripts/fuzz.sh).
stage "fuzzing (build and runs)"
scripts/fuzz.sh
stage "all passed"
