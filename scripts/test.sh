#!/usr/bin/env bash
# README command 2: install, build, and run the whole test suite through CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/bootstrap.sh
# Open MPI refuses to start as root unless told; the 2D tests run under mpirun.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
cd "${SEGMIX_BUILD_DIR:-build}"
ctest -j2 --output-on-failure --timeout 900
