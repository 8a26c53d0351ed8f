#!/usr/bin/env bash
# Install what is missing (Debian 12 packages, as root), configure and build segmix in build/.
# Used by both README commands (scripts/quickstart.sh and scripts/test.sh) and by .ci/run.
# Environment: SEGMIX_BUILD_DIR (default build), SEGMIX_CMAKE_ARGS (extra cmake arguments),
# SEGMIX_BUILD_TARGETS (default: all).
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  cmake g++ make pkg-config git python3 clang-format clang-tidy
  libsundials-dev petsc-dev libhdf5-dev openmpi-bin libopenmpi-dev
  libeigen3-dev libfmt-dev libcli11-dev libtomlplusplus-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-h5py python3-matplotlib
  paraview python3-paraview
  lammps
  libhdf5-openmpi-dev help2man man-db clang libclang-rt-14-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "segmix bootstrap: installing ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then
    echo "segmix bootstrap: missing packages and not root; install them with apt-get" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

build=${SEGMIX_BUILD_DIR:-build}
# shellcheck disable=SC2086
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release ${SEGMIX_CMAKE_ARGS:-} > "$build.configure.log" 2>&1 \
  || { cat "$build.configure.log"; exit 1; }
# SEGMIX_BUILD_TARGETS (optional, space-separated) limits what is built.
# shellcheck disable=SC2086
cmake --build "$build" -j2 ${SEGMIX_BUILD_TARGETS:+--target $SEGMIX_BUILD_TARGETS}
