#!/usr/bin/env bash
# clang-tidy (config in .clang-tidy) over the continuum sources, warnings as errors.
# Usage: scripts/tidy.sh [build-dir with compile_commands.json]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
files=$(git ls-files 'src/physics/*.cpp' 'src/numerics/*.cpp' 'src/numerics/detail/*.cpp' \
        'src/config/*.cpp' 'src/io/*.cpp' 'src/cli/common.cpp' 'src/cli/cmd_steady.cpp' \
        'src/cli/cmd_run.cpp' 'src/cli/cmd_sweep.cpp')
# shellcheck disable=SC2086
clang-tidy -p "$build" --quiet --warnings-as-errors='*' $files
