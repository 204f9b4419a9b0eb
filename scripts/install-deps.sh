#!/usr/bin/env bash
# Installs the Debian 12 packages uavrelay needs to build, test, lint and benchmark
# (docs/usage.md, "Dependencies").
# Idempotent: when every package is already present it only runs dpkg-query and exits.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config ninja-build
  clang-14 libclang-rt-14-dev libomp-14-dev clang-format-14
  libtorch-dev libopenblas0-pthread libopenblas-dev
  libeigen3-dev pybind11-dev libgdal-dev gdal-bin libyaml-cpp-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-dev python3-venv python3-pip python3-setuptools python3-wheel
  python3-numpy python3-matplotlib python3-pytest python3-sklearn python3-scipy
  python3-distributed python3-tqdm python3-torch python3-gdal python3-yaml python3-pandas
  python3-nbclient python3-nbformat python3-ipykernel python3-flake8
)

missing=()
for p in "${PACKAGES[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done

if ((${#missing[@]} == 0)); then
  exit 0
fi

echo "install-deps: installing ${#missing[@]} package(s): ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
