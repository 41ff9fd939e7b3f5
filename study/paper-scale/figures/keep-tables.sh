#!/bin/sh
# keep-tables.sh — keep the tables of one analysed paper-scale run in the repository, so that
# the figures they feed can be redrawn without its series (redraw-committed.sh).
#   usage: study/paper-scale/figures/keep-tables.sh ANALYSIS_DIR RUN [DEST_DIR]
#   ANALYSIS_DIR: OUT/analysis of `run.sh --campaign`; RUN: a run name there (dT5.6e-4);
#   DEST_DIR (default study/paper-scale/results/paper-scale/RUN).
# Kept: the run's rows of profile_summary.tsv, msd_fits.tsv and pdf_summary.tsv (header
# first), and its profile_dr_, profile_sigma_, msd_rattlers_, pdf_, hotspots_ and
# trajectory_ tables where the analysis made them. Not kept (megabytes; run.sh --campaign
# remakes them from the series): the MSD per slice, the hot grains, the whole-packing frame.
set -eu
a=${1:?usage: keep-tables.sh ANALYSIS_DIR RUN [DEST_DIR]}
r=${2:?usage: keep-tables.sh ANALYSIS_DIR RUN [DEST_DIR]}
here=$(cd "$(dirname "$0")" && pwd)
d=${3:-$here/../results/paper-scale/$r}
[ -f "$a/profile_summary.tsv" ] || { echo "keep-tables: $a/profile_summary.tsv not found: not an analysis folder of run.sh" >&2; exit 1; }
awk -F'\t' -v r="$r" 'NR > 1 && $1 == r { f = 1 } END { exit !f }' "$a/profile_summary.tsv" ||
  { echo "keep-tables: $a/profile_summary.tsv has no row for run $r" >&2; exit 1; }
mkdir -p "$d"
rows() { # TABLE: its header and the rows of run r, if the table exists and has any
  [ -f "$a/$1" ] || return 0
  awk -F'\t' -v r="$r" 'NR > 1 && $1 == r { f = 1 } END { exit !f }' "$a/$1" || return 0
  awk -F'\t' -v r="$r" 'NR == 1 || $1 == r' "$a/$1" > "$d/$1"
  echo "$d/$1"
}
rows profile_summary.tsv
rows msd_fits.tsv
rows pdf_summary.tsv
for t in profile_dr profile_sigma msd_rattlers pdf hotspots trajectory; do
  if [ -f "$a/${t}_$r.tsv" ]; then cp "$a/${t}_$r.tsv" "$d/"; echo "$d/${t}_$r.tsv"; fi
done
