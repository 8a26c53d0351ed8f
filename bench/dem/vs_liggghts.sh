#!/bin/bash
# segmix's DEM against LIGGGHTS (the peer benchmark) on the same shear cell, per core.
#
#   bench/dem/vs_liggghts.sh PEER_BENCH [build-dir]
#
# PEER_BENCH is the peer's script (LIGGGHTS-PUBLIC from Debian on the same cell; it settles
# the bed, then prints LIGGGHTS's particle-timesteps per second of a timed 5,000-step shear
# segment on 1 MPI rank). segmix runs the matching case, bench/dem/peer_cell.toml (3,834
# grains, 60 x 35 mm, P = 1000 Pa, gdot = 23 1/s), on 1 thread: it is settled once (not
# timed, like the peer's settling), then every round restarts from that settled checkpoint and
# shears 9,600 steps; the figure is the sheared phase's particle_steps_per_s.
# Both programs are pinned to the same CPU (CPU, default 1: the VM's two vCPUs can differ by
# 15-30 % for minutes) and alternate, ROUNDS rounds (default 5); each round also runs segmix on
# 2 threads (unpinned) on the same cell. Each line records the time, the load average and the
# rates; the summary gives the medians, their ratio, and the 2-thread efficiency
# E = rate(2 threads) / (2 rate(1 thread)).
# Then (unless SCALE=0) segmix-dem-bench (built with the benchmarks) measures the manuscript
# cell (19,440 grains) on 1 and 2 threads and the 100k cell (102,060 grains) on 2 threads, each
# in its own process: its summary lines give the manuscript cell's efficiency, and the 100k
# cell's per-thread rate against the standard cell's 1-thread rate with its peak RSS per
# particle (the goals: E >= 0.9, per-thread rate within 15 %, at most 1 kB per particle). The
# 100k cell's per-thread rate is given against the small cell's on 1 thread (the goal's reading:
# the size and the second thread together) and on 2 threads (the size alone).
# Each round also measures the cache-line round trip between the two CPUs
# (segmix-core-to-core, built with the benchmarks) just before the 2-thread run: on a virtual
# machine it tells where the hypervisor has placed the two vCPUs, which sets what the two
# threads pay at their blocks' boundary (docs/dem.md section 8); the summary gives its median.
# Run it on a quiet machine (stop background campaigns first).
set -euo pipefail
peer=${1:?usage: vs_liggghts.sh PEER_BENCH [build-dir]}
build=${2:-build}
here=$(cd "$(dirname "$0")" && pwd)
segmix=$(cd "$build" && pwd)/bin/segmix
rounds=${ROUNDS:-5}
cpu=${CPU:-1}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

echo "# $(date -u +%FT%TZ) $(uname -n) nproc=$(nproc) cpu=$cpu rounds=$rounds"
echo "# segmix $("$segmix" --version 2>/dev/null | head -1)"
echo "# settling the segmix bed once (not timed)..."
taskset -c "$cpu" "$segmix" dem "$here/peer_cell.toml" --threads 1 --quiet --json \
  --set run.t_end=0.001 --set run.output_interval=0.001 --checkpoint "$work/settled.ckpt" > "$work/settle.json"

json_field() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$@"; }

# cache-line round trip between the two CPUs (ns), or -1 if the tool is not built
core_to_core="$(dirname "$segmix")/segmix-core-to-core"
round_trip() {
  if [ -x "$core_to_core" ]; then "$core_to_core" | json_field /dev/stdin median_round_trip_ns; else echo -1; fi
}

seg=() seg2=() peer_rates=() trips=()
for r in $(seq 1 "$rounds"); do
  cp "$work/settled.ckpt" "$work/round.ckpt"
  taskset -c "$cpu" "$segmix" dem --restart "$work/round.ckpt" --set run.t_end=0.031 --set run.output_interval=0.03 \
    --threads 1 --quiet --json > "$work/round.json"
  s=$(json_field "$work/round.json" particle_steps_per_s)
  cp "$work/settled.ckpt" "$work/round.ckpt"
  trip=$(round_trip)
  "$segmix" dem --restart "$work/round.ckpt" --set run.t_end=0.031 --set run.output_interval=0.03 \
    --threads 2 --quiet --json > "$work/round2.json"
  s2=$(json_field "$work/round2.json" particle_steps_per_s)
  p=$(taskset -c "$cpu" bash "$peer" 0.06 5000) || true
  if [[ ! "$p" =~ ^[0-9.eE+-]+$ ]]; then
    echo "vs_liggghts.sh: the peer benchmark $peer printed no rate (\"$p\"): is LIGGGHTS installed (apt-get install liggghts)?" >&2
    exit 1
  fi
  seg+=("$s") seg2+=("$s2") peer_rates+=("$p") trips+=("$trip")
  printf '{"round": %d, "utc": "%s", "load": "%s", "segmix": %.4g, "segmix_2_threads": %.4g, "liggghts": %.4g, "ratio": %.3f, "core_round_trip_ns": %.0f}\n' \
    "$r" "$(date -u +%T)" "$(cut -d' ' -f1-3 /proc/loadavg)" "$s" "$s2" "$p" \
    "$(python3 -c "print($s/$p)")" "$trip"
done
python3 - "${seg[*]}" "${peer_rates[*]}" "${seg2[*]}" "${trips[*]}" <<'PY'
import statistics, sys
s = [float(v) for v in sys.argv[1].split()]
p = [float(v) for v in sys.argv[2].split()]
s2 = [float(v) for v in sys.argv[3].split()]
trips = [float(v) for v in sys.argv[4].split()]
ms, mp, ms2 = statistics.median(s), statistics.median(p), statistics.median(s2)
print(f'{{"summary": true, "rounds": {len(s)}, "segmix_median": {ms:.4g}, '
      f'"liggghts_median": {mp:.4g}, "ratio_of_medians": {ms / mp:.3f}, '
      f'"ratio_min": {min(a / b for a, b in zip(s, p)):.3f}, '
      f'"ratio_max": {max(a / b for a, b in zip(s, p)):.3f}, '
      f'"segmix_2_threads_median": {ms2:.4g}, "two_thread_efficiency": {ms2 / (2 * ms):.3f}, '
      f'"core_round_trip_ns_median": {statistics.median(trips):.0f}}}')
PY
if [ "${SCALE:-1}" != 0 ]; then
  bench="$(dirname "$segmix")/segmix-dem-bench"
  state="$work/bench_state.ckpt"
  echo "# manuscript cell (1 and 2 threads, 1-thread runs pinned to each CPU) and 100k cell (2 threads)"
  echo "{\"core_round_trip_ns\": $(round_trip), \"utc\": \"$(date -u +%T)\"}"
  "$bench" --state "$state" --cells small,large --threads 1,2 --repetitions "${SCALE_REPS:-3}" \
    --per-cpu | tee "$work/cells.json"
  # the 100k cell once per process: a process's peak resident set also holds what the heap
  # kept of an earlier repetition's engine (20-30 B per particle more per repetition)
  for r in $(seq "${SCALE_REPS:-3}"); do
    "$bench" --state "$state" --cells huge --threads 2 | grep '^{"cell"' | tee -a "$work/huge.json"
  done
  echo "{\"core_round_trip_ns\": $(round_trip), \"utc\": \"$(date -u +%T)\"}"
  python3 - "$work/cells.json" "$work/huge.json" <<'PY'
import json, statistics, sys
small = [json.loads(l) for l in open(sys.argv[1]) if l.startswith('{"summary"')]
small_1 = next(d["median_particle_steps_per_s"] for d in small
               if d["cell"] == "small" and d["threads"] == 1)
small_2 = next(d["median_particle_steps_per_s"] for d in small
               if d["cell"] == "small" and d["threads"] == 2)
huge = [json.loads(l) for l in open(sys.argv[2])]
rate = statistics.median(d["particle_steps_per_s"] for d in huge)
print(f'{{"summary": true, "cell": "huge", "processes": {len(huge)}, '
      f'"median_particle_steps_per_s": {rate:.4g}, "per_thread": {rate / 2:.4g}, '
      f'"per_thread_over_small_1_thread": {rate / 2 / small_1:.3f}, '
      f'"per_thread_over_small_2_threads": {rate / small_2:.3f}, '
      f'"peak_rss_bytes_per_particle_max": {max(d["peak_rss_bytes_per_particle"] for d in huge):.0f}}}')
PY
fi
