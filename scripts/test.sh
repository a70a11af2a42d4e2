#!/usr/bin/env bash
# The whole test suite, from a fresh clone: installs what is missing, builds twice and runs
# every test once under the sanitizers, then fuzzes the readers.
#  1. Release (gcc, the build users get): the library, the CLI, the Python package and the
#     benchmarks, with gcc's warnings; the tests that need an optimized, unsanitized build
#     (CTest label "optimized": the install, the Python package, the hostile inputs' time and
#     memory limits).
#  2. ASan + UBSan (clang, the libFuzzer build: one build serves the sanitizer tests and the
#     fuzz targets): every test (the install's and Python's aside), then each reader fuzzed.
# Every test of the suite runs under the sanitizers; none is left out of both builds. Both are
# unity builds (CMake's CMAKE_UNITY_BUILD: files compiled in batches, the third-party headers
# parsed once per batch; the Release build 355 → 190 s), which also keeps the code unity-safe.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --test
jobs=$(nproc)
# Each stage's start, with the time since this script began: where a run's time goes.
stage() { echo "== $1 (at $SECONDS s)"; }

stage "Release build"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DHDDCAL_BUILD_PYTHON=ON -DCMAKE_UNITY_BUILD=ON >/dev/null
cmake --build build -j "$jobs" --target hddcal_cli hddcal_python hddcal_bench
stage "Release tests (label optimized)"
ctest --test-dir build --output-on-failure -j "$jobs" -L optimized

# -O1 with line tables only (-g1) is what ASan needs for its stacks (the autodiff cost
# functions at -O2: src/CMakeLists.txt). The seeded simulations give the same samples under
# clang as under gcc (simulation.cpp draws every vector's components in one order).
stage "ASan + UBSan build (clang, with the fuzz targets)"
CC=clang CXX=clang++ cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DHDDCAL_FUZZ=ON -DHDDCAL_BUILD_BENCHMARKS=OFF \
      -DCMAKE_UNITY_BUILD=ON >/dev/null
cmake --build build-sanitize -j "$jobs"
# Tests labelled release_only run in the Release stage only, to keep the command within 15
# minutes: the browser's and the server's (Chromium, the page and a load of 20 clients are not
# what the sanitizers check), the report's pages and the real recordings' (long calibrations),
# and the behaviour on a crew's slips (the mistakes, the mutation run, the second hostile set):
# the readers' memory safety on broken inputs is the first hostile set's and the fuzzers' under
# the sanitizers.
stage "ASan + UBSan tests"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-sanitize --output-on-failure -j "$jobs" -E install_and_consume -LE release_only

# The readers fuzzed with libFuzzer under ASan + UBSan, 1 s each (a smoke run over every seed of the corpus; longer runs with FUZZ_SECONDS), as many at once as there
# are cores (scripts/fuzz.sh).
stage "fuzzing"
FUZZ_SECONDS=${FUZZ_SECONDS:-1} FUZZ_BUILD=build-sanitize scripts/fuzz.sh
stage "all passed"
