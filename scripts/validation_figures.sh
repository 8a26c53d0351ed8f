#!/usr/bin/env bash
# The figures of docs/validation.md, from the shipped DEM runs in dem_reference/ (no DEM is
# run): for each run, `segmix compare` against its case, writing the comparison's HDF5, its
# JSON summary and its plot (profiles and yR(t), DEM against continuum) into OUTDIR; every
# finished run of the reference campaign likewise, with the command recorded in its NAME.json;
# then yR_f against the overburden, DEM points and continuum curves (scripts/plot_campaign.py),
# the plateau against the contact stiffness where a condition ran at several (plot_stiffness.py),
# D_z of the Table I conditions against gdot d_bar^2 (scripts/plot_diffusion.py), and the DEM's
# plateau profiles and segregated starts against the manuscript's and the calibrated closures
# (scripts/plot_closures.py), and the calibrated closures' held-out errors, condition by
# condition, their fits run again from the recorded commands (scripts/plot_holdout.py).
#   scripts/validation_figures.sh OUTDIR [build-dir]
# Needs Debian's python3-matplotlib and python3-h5py (installed by scripts/bootstrap.sh).
set -euo pipefail
out=${1:?usage: validation_figures.sh OUTDIR [build-dir]}
here=$(cd "$(dirname "$0")/.." && pwd)
segmix=$(cd "${2:-$here/build}" && pwd)/bin/segmix
mkdir -p "$out"
# name | case | DEM run(s)
runs=(
  "standard_size_P1_60s|cases/dem/standard_size_P1.toml|dem_reference/standard_size_P1_60s_2691dd9.h5"
)
for entry in "${runs[@]}"; do
  IFS='|' read -r name case files <<< "$entry"
  dem_args=()
  for f in $files; do dem_args+=("$here/$f"); done
  "$segmix" compare "$here/$case" --dem "${dem_args[@]}" -o "$out/compare_$name.h5" \
    --plot "$out/compare_$name.png" --json > "$out/compare_$name.json"
  echo "wrote $out/compare_$name.{h5,json,png}"
done
# The campaign's runs, each with the comparison command recorded beside it.
for record in "$here"/dem_reference/campaign/*.json; do
  name=$(basename "$record" .json)
  cmd=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1])).get('compare_command', ''))" "$record")
  [ -n "$cmd" ] || continue
  read -r -a words <<< "$cmd"
  (cd "$here" && "$segmix" "${words[@]:1}" -o "$out/compare_$name.h5" --plot "$out/compare_$name.png" \
    > "$out/compare_$name.json")
  echo "wrote $out/compare_$name.{h5,json,png}"
done
/usr/bin/python3 "$here/scripts/plot_campaign.py" "$out" "$segmix"
/usr/bin/python3 "$here/scripts/plot_stiffness.py" "$out"
/usr/bin/python3 "$here/scripts/plot_diffusion.py" "$out" "$segmix"
/usr/bin/python3 "$here/scripts/plot_closures.py" "$out" "$segmix"
/usr/bin/python3 "$here/scripts/plot_holdout.py" "$out" "$segmix"
