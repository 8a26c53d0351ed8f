#!/usr/bin/env bash
# clang-tidy (config in .clang-tidy) over every source folder of src/, warnings as errors.
# Usage: scripts/tidy.sh [build-dir with compile_commands.json] [files...]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
shift || true
if [ $# -gt 0 ]; then
  files=("$@")
else
  mapfile -t files < <(git ls-files 'src/*.cpp')
fi
# Two files at a time (the CI machine has two cores); any warning fails the run.
printf '%s\n' "${files[@]}" |
  xargs -P 2 -n 4 clang-tidy -p "$build" --quiet --warnings-as-errors='*'
