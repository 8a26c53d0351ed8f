#!/usr/bin/env bash
# README command 1: install, build, and run the main job on the built-in default case
# (size mixture d = 2/4 mm at P = rho_B g h): the steady profile and its summary.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/bootstrap.sh
exec build/bin/segmix steady "$@"
