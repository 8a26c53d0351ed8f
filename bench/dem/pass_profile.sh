#!/bin/bash
# Where a DEM step's time goes, per cell: nanoseconds per particle-step in pass A (the pair
# kernel), pass B (gather and integration) and the rest of the step (rebuilds, forcing terms,
# checks), from `perf record` of segmix-dem-bench, 1 thread pinned to CPU (default 1).
# Each cell runs twice, S and 2S steps (S: STEPS_small, STEPS_large, STEPS_huge; defaults
# 2,000, 1,000, 300), sampled at F Hz (default 2,000); the difference of the two profiles is S
# steps without the bench's setup (restoring the state, tiling, its calibration loop):
#
#   t_pass = (samples_2S - samples_S) / F / (S N)    per particle-step, N particles.
#
# Compare two builds by running this on each, one after the other, on a quiet machine (stop
# background campaigns first); a perf sample is 1/F s, so a cell needs S N / rate >> 1/F.
#   bench/dem/pass_profile.sh BUILD/bin/segmix-dem-bench [STATE]
set -euo pipefail
bench=${1:?usage: pass_profile.sh SEGMIX_DEM_BENCH [STATE]}
state=${2:-/tmp/segmix_dem_bench_state.ckpt}
cpu=${CPU:-1}
freq=${F:-2000}
command -v perf > /dev/null || { echo "pass_profile.sh: needs perf (Debian: linux-perf)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
[ -f "$state" ] || "$bench" --state "$state" --cells small --threads 1 --steps 10 > /dev/null
echo "# $(date -u +%FT%TZ) $(uname -n) load: $(cut -d' ' -f1-3 /proc/loadavg); $bench"
printf "%-6s %9s %10s %10s %10s %10s\n" cell particles "pass A ns" "pass B ns" "rest ns" "step ns"
declare -A default_steps=([small]=2000 [large]=1000 [huge]=300)
for cell in small large huge; do
  var=STEPS_$cell
  steps=${!var:-${default_steps[$cell]}}
  for k in 1 2; do
    taskset -c "$cpu" perf record -q -F "$freq" -o "$work/perf$k.data" "$bench" --state "$state" \
      --cells "$cell" --threads 1 --steps $((k * steps)) 2> /dev/null |
      grep '^{"cell"' > "$work/run$k.json"
    perf report -i "$work/perf$k.data" --stdio -n --sort symbol 2> /dev/null > "$work/report$k.txt"
  done
  python3 - "$work" "$cell" "$steps" "$freq" <<'PY'
import json, re, sys
work, cell, steps, freq = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4])
def samples(k):
    out = {}
    for line in open(f"{work}/report{k}.txt"):
        m = re.match(r"\s+[0-9.]+%\s+(\d+)\s+\[[.k]\]\s+(.*)", line)
        if m:
            out[m.group(2).strip()] = out.get(m.group(2).strip(), 0) + int(m.group(1))
    return out
one, two = samples(1), samples(2)
n = json.load(open(f"{work}/run1.json"))["particles"]
def ns(match):
    d = sum(two.get(s, 0) - one.get(s, 0) for s in set(one) | set(two) if match(s))
    return 1e9 * d / freq / (steps * n)
a = ns(lambda s: "pair_forces" in s)
b = ns(lambda s: "gather_and_integrate" in s or "move_wall_grains" in s)
total = ns(lambda s: True)
print(f"{cell:6s} {n:9d} {a:10.1f} {b:10.1f} {total - a - b:10.1f} {total:10.1f}")
PY
done
