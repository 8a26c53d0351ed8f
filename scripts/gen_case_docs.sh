#!/usr/bin/env bash
# Regenerate the key tables of docs/cases.md from the executable's own key tables
# (`segmix keys --markdown`); the text outside the markers is kept. The CTest
# Docs.CaseKeysUpToDate fails when the file is out of date.
# Usage: scripts/gen_case_docs.sh [build/bin/segmix]
set -euo pipefail
exe=${1:-build/bin/segmix}
here=$(cd "$(dirname "$0")/.." && pwd)
doc="$here/docs/cases.md"
begin='<!-- BEGIN KEY TABLES (scripts/gen_case_docs.sh writes this part from `segmix keys --markdown`) -->'
end='<!-- END KEY TABLES -->'
grep -qxF -- "$begin" "$doc" && grep -qxF -- "$end" "$doc" || {
  echo "$doc: the markers are missing" >&2
  exit 1
}
tables=$(mktemp)
trap 'rm -f "$tables"' EXIT
"$exe" keys --markdown > "$tables"
awk -v begin="$begin" -v end="$end" -v tables="$tables" '
  $0 == begin { print; print ""; while ((getline line < tables) > 0) print line; print ""; skip = 1; next }
  $0 == end { skip = 0 }
  !skip { print }
' "$doc" > "$doc.tmp"
mv "$doc.tmp" "$doc"
echo "wrote $doc"
