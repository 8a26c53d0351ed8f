#!/bin/bash
# A/B of two builds of the DEM engine, side by side in one run: the two segmix-dem-bench
# binaries alternate, ROUNDS rounds (default 5), on each cell of CELLS (default small,large)
# with 1 thread pinned to CPU (default 1) and with 2 threads unpinned. Prints every run's JSON
# line, then per cell and thread count the median particle-steps/s of A and of B and B/A.
# Each round first prints the cache-line round trip between the two CPUs (CORE_TO_CORE, default
# the segmix-core-to-core beside A, if built): the vCPUs' placement, which sets what the two
# threads pay at their blocks' boundary (docs/dem.md section 8).
# Stop other work on the machine first (a background campaign: SIGTERM, it checkpoints).
#   bench/dem/ab.sh A/segmix-dem-bench B/segmix-dem-bench
set -euo pipefail
A=$1
B=$2
ROUNDS=${ROUNDS:-5}
CELLS=${CELLS:-small,large}
CPU=${CPU:-1}
STATE=${STATE:-/tmp/segmix_dem_bench_state.ckpt}
out=$(mktemp)
trap 'rm -f "$out"' EXIT
echo "# $(date -u +%FT%TZ) $(uname -n) nproc=$(nproc) load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# A = $A"
echo "# B = $B"
[ -f "$STATE" ] || "$A" --state "$STATE" --cells small --threads 1 --steps 10 > /dev/null
CORE_TO_CORE=${CORE_TO_CORE:-$(dirname "$A")/segmix-core-to-core}
for r in $(seq "$ROUNDS"); do
  if [ -x "$CORE_TO_CORE" ]; then echo "# round $r, $(date -u +%T): $("$CORE_TO_CORE")"; fi
  for cell in ${CELLS//,/ }; do
    for side in A B; do
      bin=$A
      [ "$side" = B ] && bin=$B
      line=$(taskset -c "$CPU" "$bin" --state "$STATE" --cells "$cell" --threads 1 2>/dev/null | grep "^{\"cell\"")
      echo "$side $line" | tee -a "$out"
      line=$("$bin" --state "$STATE" --cells "$cell" --threads 2 2>/dev/null | grep "^{\"cell\"")
      echo "$side $line" | tee -a "$out"
    done
  done
done
python3 - "$out" <<'PY'
import json, statistics, sys
runs = {}
for row in open(sys.argv[1]):
    side, _, js = row.partition(" ")
    d = json.loads(js)
    runs.setdefault((d["cell"], d["threads"], side), []).append(d["particle_steps_per_s"])
for (cell, threads) in sorted({(c, t) for c, t, _ in runs}):
    a = statistics.median(runs[(cell, threads, "A")])
    b = statistics.median(runs[(cell, threads, "B")])
    print(f"{cell} cell, {threads} thread(s): A {a/1e6:.2f} M, B {b/1e6:.2f} M particle-steps/s "
          f"(medians of {len(runs[(cell, threads, 'A')])}): B/A = {b/a:.3f}")
PY
