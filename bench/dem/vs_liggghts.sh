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
# 15-30 % for minutes) and alternate, ROUNDS rounds (default 5). Each line records the time,
# the load average and both rates; the last lines give the medians and their ratio.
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

seg=() peer_rates=()
for r in $(seq 1 "$rounds"); do
  cp "$work/settled.ckpt" "$work/round.ckpt"
  taskset -c "$cpu" "$segmix" dem --restart "$work/round.ckpt" --set run.t_end=0.031 --set run.output_interval=0.03 \
    --threads 1 --quiet --json > "$work/round.json"
  s=$(json_field "$work/round.json" particle_steps_per_s)
  p=$(taskset -c "$cpu" bash "$peer" 0.06 5000)
  seg+=("$s") peer_rates+=("$p")
  printf '{"round": %d, "utc": "%s", "load": "%s", "segmix": %.4g, "liggghts": %.4g, "ratio": %.3f}\n' \
    "$r" "$(date -u +%T)" "$(cut -d' ' -f1-3 /proc/loadavg)" "$s" "$p" \
    "$(python3 -c "print($s/$p)")"
done
python3 - "${seg[*]}" "${peer_rates[*]}" <<'PY'
import statistics, sys
s = [float(v) for v in sys.argv[1].split()]
p = [float(v) for v in sys.argv[2].split()]
ms, mp = statistics.median(s), statistics.median(p)
print(f'{{"summary": true, "rounds": {len(s)}, "segmix_median": {ms:.4g}, '
      f'"liggghts_median": {mp:.4g}, "ratio_of_medians": {ms / mp:.3f}, '
      f'"ratio_min": {min(a / b for a, b in zip(s, p)):.3f}, '
      f'"ratio_max": {max(a / b for a, b in zip(s, p)):.3f}}}')
PY
