#!/bin/sh
# slices.sh — where in the column a sudden compaction happens (docs/paper-scale.md,
# claim 4: the collapses of the μ = 1 and k_n 1e4 packings). Prints, per slice of the
# height at CYCLE_A, the grains' displacement between the frames at phase 0 of CYCLE_A
# and CYCLE_B: the number of grains, how many moved by more than 0.1 d, the median
# |displacement| and the median vertical displacement, in diameters; the header lines
# give the column height, the coordination and φ at both frames. The table is
# `dilato-profile --between A:B` (docs/analysis.md §2); this prints it.
#   study/paper-scale/targeted/slices.sh SERIES.h5 CYCLE_A CYCLE_B [SLICE_D] [LABEL]
# SLICE_D: the slice thickness (default 20 d); LABEL: the first comment line (default the
# file's path). TOOLS: the folder of dilato-profile (default: PATH, else the build/ of
# this checkout). Seconds.
set -eu
[ $# -ge 3 ] || { echo "usage: slices.sh SERIES.h5 CYCLE_A CYCLE_B [SLICE_D] [LABEL]" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
tool=""
for t in ${TOOLS:+$TOOLS/dilato-profile} "$(command -v dilato-profile 2> /dev/null || true)" \
         "$here/../../../build/dilato-profile"; do
  [ -n "$t" ] && [ -x "$t" ] && { tool=$t; break; }
done
[ -n "$tool" ] || { echo "slices.sh: no dilato-profile (set TOOLS to the folder of the analysis tools)" >&2; exit 1; }
case "$2$3" in *[!0-9]*) echo "slices.sh: CYCLE_A and CYCLE_B must be whole numbers" >&2; exit 2 ;; esac
[ "$2" -lt "$3" ] || { echo "slices.sh: need CYCLE_A < CYCLE_B" >&2; exit 2; }
tmp=$(mktemp -d /tmp/slices.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
"$tool" --between "$2:$3" --slice "${4:-20}" --label "${5:-$1}" --out "$tmp" "$1" 2> "$tmp/err" ||
  { sed 's/^dilato-profile: /slices.sh: /' "$tmp/err" >&2; exit 1; }
cat "$tmp"/displacement_*_"$2-$3".tsv
