#!/usr/bin/env bash
# Installs the Debian 12 packages hddcal builds with; with --test also those its whole test
# suite needs (the Python package's, headless Chromium for the HTML report, clang and its
# libFuzzer runtime for the readers' fuzz targets).
# Idempotent: does nothing when everything is present. Run as root (or with sudo available).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libceres-dev libcli11-dev nlohmann-json3-dev libfmt-dev libfast-float-dev
  libgtest-dev libgmock-dev libbenchmark-dev libjs-chart.js libmuparser-dev libgeographiclib-dev
  libsqlite3-dev libssl-dev libproj-dev proj-data libpugixml-dev libdxflib-dev libcpp-httplib-dev
)
if [[ "${1:-}" == "--test" ]]; then
  packages+=(pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib chromium fonts-dejavu-core
             clang libclang-rt-14-dev time proj-bin gdal-bin python3-websocket python3-venv python3-pip python3-setuptools)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  sudo=""
  [[ $(id -u) -eq 0 ]] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
