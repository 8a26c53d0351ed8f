#!/usr/bin/env bash
# Build the libFuzzer targets (fuzz/, clang, address + undefined-behaviour sanitizers) in
# build-fuzz/ and run each for a bounded time from a seed corpus: the shipped cases for the case
# reader, small generated CSV and HDF5 files for the file readers. A crash, a sanitizer report or
# a broken post-condition stops the run with the input saved under build-fuzz/artifacts/<target>/
# (turn it into a regression test in tests/: the reader's exact InputError message).
# Environment: SEGMIX_FUZZ_SECONDS (per target, default 60), SEGMIX_FUZZ_TARGETS (default all).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${SEGMIX_FUZZ_SECONDS:-60}
targets=${SEGMIX_FUZZ_TARGETS:-fuzz_case fuzz_profile_csv fuzz_velocity_csv fuzz_velocity_h5}
build=build-fuzz

# shellcheck disable=SC2086
CC=clang CXX=clang++ SEGMIX_BUILD_DIR=$build SEGMIX_BUILD_TARGETS="$(printf 'segmix_%s ' $targets)" \
  SEGMIX_CMAKE_ARGS="-DSEGMIX_FUZZ=ON -DSEGMIX_BUILD_TESTS=OFF -DSEGMIX_BUILD_BENCHMARKS=OFF ${SEGMIX_CMAKE_ARGS:-}" \
  bash scripts/bootstrap.sh

seeds=$build/seeds
rm -rf "$seeds"
mkdir -p "$seeds"/{fuzz_case,fuzz_profile_csv,fuzz_velocity_csv,fuzz_velocity_h5}
find cases -name '*.toml' -exec cp {} "$seeds/fuzz_case/" \;
printf 'y,c\n0,0.2\n0.0125,0.5\n0.025,0.9\n' > "$seeds/fuzz_profile_csv/header.csv"
printf '# comment\n0.0,1\n1e-3,0\n2.5e-2,0.25\n' > "$seeds/fuzz_profile_csv/comment.csv"
# The fuzz targets' grid is cells_x = 4 by cells = 3 (fuzz/fuzz_velocity.hpp).
printf '0,0.1,0.2,0.3\n# middle row\n1,1.1,1.2,1.3\n2,2.1,2.2,-2.3\n' > "$seeds/fuzz_velocity_csv/grid.csv"
printf '0,0,0\n' > "$seeds/fuzz_velocity_csv/short.csv"
/usr/bin/python3 - "$seeds/fuzz_velocity_h5" <<'PY'
import sys
import h5py
import numpy as np
d = sys.argv[1]
u = np.arange(12, dtype=float).reshape(3, 4) * 0.1
with h5py.File(f"{d}/u.h5", "w") as f:
    f["u"] = u
with h5py.File(f"{d}/uv.h5", "w") as f:
    f["u"] = u
    f["v"] = -u
with h5py.File(f"{d}/wrong_shape.h5", "w") as f:
    f["u"] = np.zeros((4, 3))
with h5py.File(f"{d}/ints.h5", "w") as f:
    f["u"] = np.ones((3, 4), dtype=np.int32)
PY

status=0
for t in $targets; do
  corpus=$build/corpus/$t artifacts=$build/artifacts/$t/
  mkdir -p "$corpus" "$artifacts"
  echo "== $t for ${seconds} s"
  # libhdf5 itself (Debian's 1.10.8, not instrumented) leaks a few hundred bytes per H5Fopen of
  # some corrupted files and mallocs sizes read from them: a plain H5Fopen/H5Dopen/H5Fclose loop
  # over the same inputs leaks alike. Leak checks would stop at HDF5's findings, and the giant
  # mallocs must fail as they do outside ASan (HDF5 then reports an error and segmix an
  # InputError). segmix's own code is still checked for every memory error and post-condition.
  extra=() asan=${ASAN_OPTIONS:-}
  case $t in *_csv) extra=(-dict=fuzz/csv.dict) ;; esac
  if [ "$t" = fuzz_velocity_h5 ]; then
    extra=(-detect_leaks=0)
    asan="allocator_may_return_null=1:detect_leaks=0${asan:+:$asan}"
  fi
  # -timeout: an input taking longer than 10 s is a finding (readers are linear in their input).
  if ! ASAN_OPTIONS=$asan "$build/bin/segmix_$t" "${extra[@]}" -max_total_time="$seconds" \
      -timeout=10 -rss_limit_mb=2048 \
      -artifact_prefix="$artifacts" -print_final_stats=1 "$corpus" "$seeds/$t" \
      > "$build/$t.log" 2>&1; then
    echo "$t: finding (log $build/$t.log, input in $artifacts)"
    tail -n 40 "$build/$t.log"
    status=1
  else
    grep -E '^stat::number_of_executed_units|^Done' "$build/$t.log" || true
  fi
done
exit "$status"
