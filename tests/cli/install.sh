#!/usr/bin/env bash
# Installs hddcal into a prefix and builds examples/consumer against the installed package.
set -eu
src=$1; build=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
cmake -S "$src/examples/consumer" -B "$tmp/consumer" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" >/dev/null
cmake --build "$tmp/consumer" >/dev/null
"$tmp/consumer/consumer" "$src/tests/data/paper-unit.procedure.csv"
"$tmp/prefix/bin/hddcal" --version
echo "1 passed, 0 failed"
