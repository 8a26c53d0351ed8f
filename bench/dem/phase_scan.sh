#!/bin/bash
# How the two threads' efficiency follows the placement of the two vCPUs: N times (default 30),
# PAUSE seconds apart (default 10), the cache-line round trip between the two CPUs
# (segmix-core-to-core), the small cell's rate on 1 thread (CPU 1) and on 2 threads
# (segmix-dem-bench --cells small), and the round trip again; one JSON line per iteration, the
# efficiency E = rate(2 threads) / (2 rate(1 thread)). docs/dem.md section 8.
#   bench/dem/phase_scan.sh [build-dir]
# Run it on a quiet machine (stop background campaigns first).
set -euo pipefail
build=${1:-build}
bin=$(cd "$build" && pwd)/bin
state=${STATE:-/tmp/segmix_dem_bench_state.ckpt}
field() { python3 -c "import json,sys; print(json.loads(sys.stdin.readline())[sys.argv[1]])" "$1"; }
rate() { grep '^{"cell"' | field particle_steps_per_s; }
echo "# $(date -u +%FT%TZ) $(uname -n) $("$bin/segmix" --version | head -1); load $(cut -d' ' -f1-3 /proc/loadavg)"
[ -f "$state" ] || "$bin/segmix-dem-bench" --state "$state" --cells small --threads 1 --steps 10 > /dev/null
for i in $(seq 1 "${N:-30}"); do
  before=$("$bin/segmix-core-to-core" | field median_round_trip_ns)
  r1=$(taskset -c 1 "$bin/segmix-dem-bench" --state "$state" --cells small --threads 1 2>/dev/null | rate)
  r2=$("$bin/segmix-dem-bench" --state "$state" --cells small --threads 2 2>/dev/null | rate)
  after=$("$bin/segmix-core-to-core" | field median_round_trip_ns)
  python3 -c "import sys; r1, r2 = float(sys.argv[4]), float(sys.argv[5]); print(
      f'{{\"i\": {sys.argv[1]}, \"utc\": \"{sys.argv[2]}\", \"load\": \"{sys.argv[3]}\", '
      f'\"round_trip_ns_before\": {sys.argv[6]}, \"round_trip_ns_after\": {sys.argv[7]}, '
      f'\"small_1_thread\": {r1:.4g}, \"small_2_threads\": {r2:.4g}, \"efficiency\": {r2 / (2 * r1):.3f}}}')" \
    "$i" "$(date -u +%T)" "$(cut -d' ' -f1 /proc/loadavg)" "$r1" "$r2" "$before" "$after"
  sleep "${PAUSE:-10}"
done
