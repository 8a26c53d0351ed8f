#!/bin/sh
# Continue an interrupted shear from its newest restart file:
#   sh resume.sh        one process (lmp)
#   sh resume.sh N      N MPI ranks (mpirun -n N lmp; MPIRUN=srun or another launcher taking -n)
# LMP names the LAMMPS executable (default lmp). The interrupted run wrote frames, series rows
# and profile blocks past that restart's step; they are dropped first (the resumed run writes
# those steps again), so the outputs stay one run in step order, as segmix compare reads them.
set -eu
cd "$(dirname "$0")"
step=$(ls restart.* 2>/dev/null | sed 's/^restart.//' | grep -E '^[0-9]+$' | sort -n | tail -n 1)
if [ -z "$step" ]; then
  echo "resume.sh: no restart.STEP file in $(pwd): start the run with lmp -in in.shear" >&2
  exit 2
fi
echo "resume.sh: continuing from restart.$step (sheared step $step)"
trim() {  # trim FILE AWK-PROGRAM: keep what the program prints, atomically
  [ -f "$1" ] || return 0
  awk -v s="$step" "$2" "$1" > "$1.trim" && mv "$1.trim" "$1"
}
# dump frames: 'ITEM: TIMESTEP' then the step; a frame is kept when its step is below s
trim dump.shear '/^ITEM: TIMESTEP/ { getline st; keep = (st + 0 < s + 0); if (keep) print; if (keep) print st; next } keep'
# series rows: step in column 1; the comment lines above the first row kept (fix print adds
# its title again where a resumed run starts appending: dropped, here and after the run)
series_program='/^#/ { if (!rows) print; next } $1 + 0 < s + 0 { rows = 1; print }'
trim series.txt "$series_program"
# profile blocks: a header line 'STEP CHUNKS COUNT' (unindented) then indented chunk rows
for f in profiles.txt profiles.txt.*; do
  trim "$f" '/^#/ { print; next } /^[0-9]/ { keep = ($1 + 0 < s + 0) } keep'
done
status=0
if [ $# -ge 1 ]; then
  ${MPIRUN:-mpirun} -n "$1" "${LMP:-lmp}" -in in.resume -var restart_file "restart.$step" || status=$?
else
  "${LMP:-lmp}" -in in.resume -var restart_file "restart.$step" || status=$?
fi
step=999999999999999999
trim series.txt "$series_program"
exit $status
