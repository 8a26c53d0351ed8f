#!/usr/bin/env bash
# Build the libFuzzer targets (fuzz/, clang, address + undefined-behaviour sanitizers) in
# build-fuzz/ and run each for a bounded time from a seed corpus: the shipped cases for the case
# reader, small CSV files for the CSV readers, and for the HDF5 velocity reader descriptions of
# valid HDF5 files (the target writes the file; why, at the seeds below). A crash, a sanitizer
# report (leaks included) or a broken post-condition stops the run with the input saved under
# build-fuzz/artifacts/<target>/ (turn it into a regression test in tests/: the reader's exact
# InputError message).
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
# fuzz_velocity_h5 reads its input as a description of a valid HDF5 file (the encoding is in
# fuzz/fuzz_velocity_h5.cpp; missing bytes read as 0), not as the file's bytes: libhdf5 1.10's
# parser is not robust against corrupted files (it crashes inside H5Lexists on some), which
# segmix cannot fix; segmix's own checks are what is fuzzed. Seeds, byte by byte:
# format, then /u /v /w /grid/u each: kind [type shape layout fill values... attributes].
h5=$seeds/fuzz_velocity_h5
# /u float64 [3, 4] contiguous, written: 0, 1, -1, 0.1, ... (accepted).
printf '\0\1\0\0\0\0\0\1\2\3\4\5\6\0\1\2\3\4\0' > "$h5/u.bin"
# /u as above; /v float32 big-endian [3, 4] chunked 2 x 3 + deflate, with a string attribute.
printf '\0\1\0\0\0\0\0\1\2\3\4\5\6\0\1\2\3\4\0\1\3\0\3\1\2\0\1\2\3\4\0\1\2\3\4\0\1\2\1\0\1\0' \
  > "$h5/uv.bin"
# /u float64 with DBL_MAX / 2 (accepted) and the next double above (rejected: the mean overflows).
printf '\0\1\0\0\0\0\12\12\12\12\12\12\12\12\12\12\12\12\0' > "$h5/limit.bin"
printf '\0\1\0\0\0\0\12\12\12\12\12\12\12\12\12\12\12\13\0' > "$h5/above_limit.bin"
# /u float64 raw bytes: 0x80 then 8 bytes per value (a NaN payload among finite values).
printf '\0\1\0\0\0\0\200\0\0\0\0\0\0\360\77\200\1\0\0\0\0\0\370\177' > "$h5/raw.bin"
# Latest format: /u a soft link to /grid/u, an int64 big-endian [3, 4] compact dataset left
# unwritten with fill value 1; /w a group with a double attribute (-1).
printf '\1\3\3\0\2\1\0\0\2\1\7\0\1\1\1\0' > "$h5/link_fill.bin"
# /u [4, 3] (transposed), /u int32 [3, 4] (accepted), /u an 8-byte string, /u a group, /u a
# dangling soft link (to /w).
printf '\0\1\0\1\0\0' > "$h5/transposed.bin"
printf '\0\1\4\0\0\0\1\2\3\4\5\6\0\1\2\3\4\5' > "$h5/int32.bin"
printf '\0\1\10\0\0\0\1\2\3\4' > "$h5/string.bin"
printf '\0\2\0' > "$h5/group.bin"
printf '\0\3\2' > "$h5/dangling.bin"

status=0
for t in $targets; do
  corpus=$build/corpus/$t artifacts=$build/artifacts/$t/
  mkdir -p "$corpus" "$artifacts"
  echo "== $t for ${seconds} s"
  extra=()
  case $t in *_csv) extra=(-dict=fuzz/csv.dict) ;; esac
  # -timeout: an input taking longer than 10 s is a finding (readers are linear in their input).
  if ! "$build/bin/segmix_$t" "${extra[@]}" -max_total_time="$seconds" \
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
