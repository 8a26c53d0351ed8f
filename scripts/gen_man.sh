#!/usr/bin/env bash
# Man pages from the executable's own --help (help2man): segmix.1 for the program and one
# segmix-<subcommand>.1 per subcommand listed under "Subcommands:" in `segmix --help`, so a new
# subcommand gets its page without editing this script. Run by the CMake target segmix_man.
# Usage: scripts/gen_man.sh EXE OUT_DIR VERSION DOC_DIR CASES_DIR  (the last two as installed;
#        HELP2MAN overrides the help2man program)
set -euo pipefail
exe=$1 out=$2 version=$3 doc_dir=$4 cases_dir=$5
help2man=${HELP2MAN:-help2man}
mkdir -p "$out"
rm -f "$out"/segmix*.1

# "  name   description" rows of the Subcommands: block, up to the next blank line.
subcommands() {
  "$exe" --help | awk '/^Subcommands:/ { on = 1; next } on && /^$/ { exit }
                       on && /^  [a-z]/ { name = $1; sub(/^  [^ ]+ +/, ""); print name "\t" $0 }'
}

common_sections() {
  cat <<'MAN'
[EXIT STATUS]
0 success; 2 bad input (case file, override, command line: one message naming the file, the key
and the reason, nothing written); 3 numerical failure (the output computed so far is kept, valid);
4 internal or I/O error.
MAN
}

include=$(mktemp)
trap 'rm -f "$include"' EXIT
{
  common_sections
  echo "[SEE ALSO]"
  sep=""
  while IFS=$'\t' read -r name _; do
    printf '%s.BR segmix\\-%s (1)' "$sep" "$name"
    sep=$',\n'
  done < <(subcommands)
  printf '\n.PP\nThe model, the case keys and the numerics: %s (*.md).\n' "$doc_dir"
  printf 'The shipped cases with their expected summaries: %s.\n' "$cases_dir"
} > "$include"
"$help2man" --no-info --section=1 --source="segmix $version" --manual="segmix manual" \
  --version-string="segmix $version" --include="$include" \
  --name="granular segregation in confined shear flows (continuum model and DEM)" \
  --output="$out/segmix.1" "$exe"

while IFS=$'\t' read -r name description; do
  { common_sections; printf '[SEE ALSO]\n.BR segmix (1)\n'; } > "$include"
  "$help2man" --no-info --section=1 --source="segmix $version" --manual="segmix manual" \
    --version-string="segmix-$name $version" --help-option="$name --help" \
    --include="$include" --name="$description" --output="$out/segmix-$name.1" "$exe"
done < <(subcommands)
echo "wrote $(ls "$out"/segmix*.1 | wc -l) man pages to $out"
