#!/bin/bash
# segmix's DEM against LAMMPS on the same exported shear cell: the wall time each takes for the
# same simulated time, side by side (docs/validation.md, the LAMMPS cross-check).
#
#   bench/dem/vs_lammps.sh DECK_DIR LAMMPS_RESTART SEGMIX_CHECKPOINT [build-dir]
#
# DECK_DIR is a `segmix dem export --engine lammps` directory (its in.resume), LAMMPS_RESTART a
# restart file of that run in the sheared phase, SEGMIX_CHECKPOINT a checkpoint of segmix's own
# run of the same case in its sheared phase. Each round runs, alternately, LAMMPS from the
# restart for STEPS steps (default 20,000) on N ranks (mpirun -n N lmp, in a copy of the deck
# without its dumps, prints and restart files) and segmix from the checkpoint for the same
# simulated time on N threads, for N = 1 and 2; ROUNDS rounds (default 3). The figures are
# LAMMPS's "Loop time" and segmix's shear_wall_s, both of the time loop alone, as particle-steps
# per second; the summary gives the medians and their ratio. Run it on a quiet machine.
set -euo pipefail
deck=${1:?usage: vs_lammps.sh DECK_DIR LAMMPS_RESTART SEGMIX_CHECKPOINT [build-dir]}
restart=$(cd "$(dirname "$2")" && pwd)/$(basename "$2")
checkpoint=$(cd "$(dirname "$3")" && pwd)/$(basename "$3")
build=${4:-build}
segmix=$(cd "$build" && pwd)/bin/segmix
steps=${STEPS:-20000}
rounds=${ROUNDS:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

# the deck without its frames, wall series and restart files (its files it includes beside
# it), running STEPS steps from the restart
cp "$deck"/*.lmp "$work"/ 2>/dev/null || true
grep -v -E '^(dump|dump_modify|restart|fix +series) ' "$deck/in.resume" |
  sed -E "s/^run .*/run $steps/" > "$work/in.bench"
# segmix: the same simulated time (dt of the deck: its timestep line)
dt=$(awk '$1 == "timestep" { print $2; exit }' "$work/in.bench")
t0=$(python3 -c "import h5py,sys; print(h5py.File(sys.argv[1],'r')['shear_cell/sheared_time'][()])" "$checkpoint" 2>/dev/null ||
  /usr/bin/python3 -c "import h5py,sys; print(h5py.File(sys.argv[1],'r')['shear_cell/sheared_time'][()])" "$checkpoint")
t_end=$(python3 -c "print(repr($t0 + $steps * $dt))")
# the grains (the data file's atoms also count the top wall's)
atoms=$(/usr/bin/python3 -c "import h5py,sys; print(h5py.File(sys.argv[1],'r')['particles/x'].shape[0])" "$checkpoint")

echo "# $(date -u +%FT%TZ) $(uname -n) nproc=$(nproc) steps=$steps dt=$dt grains=$atoms rounds=$rounds"
echo "# $(lmp -h 2>/dev/null | grep -m1 -i 'Large-scale' || echo lmp) / segmix $("$segmix" --version | head -1)"
echo "# round n engine wall_s particle_steps_per_s load1"
for r in $(seq 1 "$rounds"); do
  for n in 1 2; do
    (cd "$work" && mpirun -n "$n" lmp -in in.bench -var restart_file "$restart" -log none > lmp.out 2>&1)
    loop=$(awk '/^Loop time of/ { print $4 }' "$work/lmp.out" | tail -n 1)
    echo "$r $n lammps $loop $(python3 -c "print($steps * $atoms / $loop)") $(cut -d' ' -f1 /proc/loadavg)"
    cp "$checkpoint" "$work/s.ckpt"
    "$segmix" dem --restart "$work/s.ckpt" --set run.t_end="$t_end" --threads "$n" --quiet --json \
      -o "$work/s.h5" > "$work/s.json"
    rm -f "$work/s.h5" "$work/s.xmf"
    python3 - "$work/s.json" "$r" "$n" <<'EOF'
import json, sys
j = json.load(open(sys.argv[1]))
print(sys.argv[2], sys.argv[3], "segmix", j["shear_wall_s"], j["particle_steps_per_s"],
      open("/proc/loadavg").read().split()[0])
EOF
  done
done | tee "$work/rows.txt"
python3 - "$work/rows.txt" <<'EOF'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
for n in ("1", "2"):
    rate = {e: statistics.median(float(r[4]) for r in rows if r[1] == n and r[2] == e)
            for e in ("lammps", "segmix")}
    print(f"# {n} rank(s)/thread(s): median particle-steps/s segmix {rate['segmix']:.4g}, "
          f"LAMMPS {rate['lammps']:.4g}: segmix / LAMMPS = {rate['segmix'] / rate['lammps']:.2f}")
EOF
