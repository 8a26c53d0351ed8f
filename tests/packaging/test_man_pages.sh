#!/usr/bin/env bash
# The man pages render (man -l) and say what --help says: segmix.1 names every subcommand that
# `segmix --help` lists, and each segmix-<subcommand>.1 carries every long option of
# `segmix <subcommand> --help`.
# Usage: test_man_pages.sh EXE MAN_DIR
set -euo pipefail
exe=$1 dir=$2
fail=0
render() { MANWIDTH=200 man --pager=cat -l "$1" 2> /dev/null; }

mapfile -t subs < <("$exe" --help | awk '/^Subcommands:/ { on = 1; next } on && /^$/ { exit }
                                         on && /^  [a-z]/ { print $1 }')
[ ${#subs[@]} -ge 1 ] || { echo "no subcommands found in $exe --help"; exit 1; }
main=$(render "$dir/segmix.1")
grep -q "^NAME" <<< "$main" || { echo "segmix.1 does not render (no NAME section)"; fail=1; }
for s in "${subs[@]}"; do
  grep -qE "^ +$s( |$)" <<< "$main" || { echo "segmix.1 does not name subcommand '$s'"; fail=1; }
  grep -q "segmix-$s(1)" <<< "$main" || { echo "segmix.1 SEE ALSO lacks segmix-$s(1)"; fail=1; }
  page="$dir/segmix-$s.1"
  [ -f "$page" ] || { echo "no man page $page"; fail=1; continue; }
  text=$(render "$page")
  grep -q "^NAME" <<< "$text" || { echo "$page does not render"; fail=1; }
  grep -q "segmix $s" <<< "$text" || { echo "$page lacks the usage 'segmix $s'"; fail=1; }
  # Every long option of the subcommand's --help appears in its page.
  for opt in $("$exe" "$s" --help | grep -oE -- '--[a-z][a-z0-9-]*' | sort -u); do
    grep -qF -- "$opt" <<< "$text" || { echo "$page lacks option $opt"; fail=1; }
  done
done
[ "$fail" -eq 0 ] && echo "man pages: segmix.1 and ${#subs[@]} subcommand pages agree with --help"
exit "$fail"
