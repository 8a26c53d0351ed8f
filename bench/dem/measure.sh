#!/bin/bash
# Reproduce the performance figures of docs/dem.md section 8 (run from the repository root
# after building segmix-dem-bench into build-dem/bin). Records the machine load with each line.
#   bench/dem/measure.sh [build-dir]
set -euo pipefail
BIN=${1:-build-dem}/bin/segmix-dem-bench
STATE=${STATE:-/tmp/segmix_dem_bench_state.ckpt}
echo "# $(date -u +%FT%TZ) $(uname -n) nproc=$(nproc) load: $(cut -d' ' -f1-3 /proc/loadavg)"
for cell in small large; do
  for t in 1 2; do
    echo "# load before: $(cut -d' ' -f1-3 /proc/loadavg)"
    "$BIN" --state "$STATE" --cells "$cell" --threads "$t"
  done
done
