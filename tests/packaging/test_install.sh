#!/usr/bin/env bash
# `cmake --install` into a fresh prefix ships the licence, the docs, every shipped case with its
# expected summary and the man pages, byte-identical to their sources, and exports a CMake
# package whose targets name no library by absolute path (a consumer's own find resolves them).
# Usage: test_install.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix" > /dev/null
fail=0
same() { cmp -s "$1" "$2" || { echo "installed $2 differs from (or lacks) $1"; fail=1; }; }

doc="$prefix/share/doc/segmix"
same "$src/LICENSE" "$doc/LICENSE"
same "$src/README.md" "$doc/README.md"
for f in "$src"/docs/*.md "$src"/docs/figures/*; do same "$f" "$doc/${f#"$src"/docs/}"; done
n_cases=0
while IFS= read -r f; do
  same "$src/cases/$f" "$prefix/share/segmix/cases/$f"
  n_cases=$((n_cases + 1))
done < <(cd "$src/cases" && find . -name '*.toml' -o -name '*.expected.json' | sed 's|^\./||')
n_installed=$(find "$prefix/share/segmix/cases" -name '*.toml' | wc -l)
n_source=$(find "$src/cases" -name '*.toml' | wc -l)
[ "$n_installed" -eq "$n_source" ] || { echo "$n_installed of $n_source cases installed"; fail=1; }
if [ -d "$build/man" ]; then
  for f in "$build"/man/*.1; do same "$f" "$prefix/share/man/man1/$(basename "$f")"; done
fi
# Absolute paths to libraries in the exported targets would pin the build machine's layout.
if grep -nE '(^|[;" ])/[^;" ]*\.(so|a)([;" ]|$)' "$prefix"/lib*/cmake/segmix/segmixTargets*.cmake; then
  echo "the exported targets name libraries by absolute path (above)"
  fail=1
fi
[ "$fail" -eq 0 ] && echo "install: LICENSE, README, docs, $n_cases case files, man pages ok"
exit "$fail"
