#!/bin/bash
# Reproduce the performance figures of docs/dem.md section 8 (run from the repository root
# after building segmix-dem-bench). Each cell is measured REPS rounds (default 5) alternating
# 1 thread (pinned to each CPU in turn) and 2 threads; each line records the load and a
# calibration loop's time, and the summary lines give the median rates and the parallel
# efficiency against the faster core and against the sum of the cores.
#   bench/dem/measure.sh [build-dir]
set -euo pipefail
BIN=${1:-build}/bin/segmix-dem-bench
STATE=${STATE:-/tmp/segmix_dem_bench_state.ckpt}
echo "# $(date -u +%FT%TZ) $(uname -n) nproc=$(nproc) load: $(cut -d' ' -f1-3 /proc/loadavg)"
for cell in small large; do
  "$BIN" --state "$STATE" --cells "$cell" --threads 1,2 --repetitions "${REPS:-5}" --per-cpu
done
