#!/usr/bin/env bash
# Installs the Debian 12 packages that tricept needs to build, test and benchmark (the Python
# module: pybind11, Python's headers, numpy, pytest and matplotlib for its tests and example, venv,
# setuptools and wheel for `pip install .`; the history: SQLite, libpq and a PostgreSQL server for its tests; the
# report's browser test: Chromium and pdfinfo; design: pagmo 2 for NSGA-II, Open MPI; Ninja for
# .ci/run's sanitizer build; strace for the durable-output test). Idempotent:
# does nothing when all are present. Needs root (or sudo) only when something is missing.
set -euo pipefail
packages=(g++ make cmake libeigen3-dev libceres-dev catch2 libcli11-dev libyaml-cpp-dev
          nlohmann-json3-dev libboost-dev libxsimd-dev libbenchmark-dev doxygen gnuplot-nox clang libclang-rt-14-dev
          pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib python3-venv python3-setuptools python3-wheel chromium poppler-utils
          libpagmo-dev libopenmpi-dev openmpi-bin ninja-build strace libsqlite3-dev libpq-dev postgresql)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "install-deps: installing ${missing[*]}" >&2
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
