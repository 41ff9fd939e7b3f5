#!/bin/sh
# redraw-committed.sh — redraw the paper-scale figures that the committed tables allow,
# without the series (they are not in the repository): Figs. 1, 2 and 4 of
# study/paper-scale/results/png/ and the Fig. 1 of results/paper-scale/narrow/.
#   usage: study/paper-scale/figures/redraw-committed.sh [BUILD_DIR] [OUT_DIR]
#          (defaults: build, out/figures-committed; the PNGs land in OUT/png/ and
#          OUT/narrow/png/: copy them over the committed ones to update those)
# 1. dilato-compaction recomputes every compaction statistic from the committed
#    φ-per-cycle tables (compaction_RUN.tsv, fed in the row order of the committed
#    summary, so that the family numbers stay);
# 2. the profile and MSD summaries and the profile tables that were kept are gathered
#    in OUT/analysis: the L = 30 runs of the first campaign have summaries only; the runs
#    analysed again from their regenerated series (results/paper-scale/dT*/: 53 ΔT_c,
#    27 ΔT_c, and those regenerated since) and the widths runs have their profile tables
#    too, and their own summary rows replace the first campaign's, so Fig. 2(a, b) draws
#    those and names the runs it has no table for;
# 3. plot.sh draws, with the packing scatter of results/paper-scale/packing_scatter.tsv
#    in Fig. 1c and the widths summaries in Fig. 2c/d.
# Figs. 3 and 5 need the MSD, trajectory, P(Δx) and hot-grain tables of the series,
# which were not kept: `run.sh --campaign` redraws them from a campaign folder.
set -e
build=${1:-build}
out=${2:-out/figures-committed}
here=$(cd "$(dirname "$0")" && pwd)
R="$here/../results"
[ -x "$build/dilato-compaction" ] || { echo "redraw-committed: $build/dilato-compaction not found: build first" >&2; exit 1; }
command -v gnuplot >/dev/null || { echo "redraw-committed: gnuplot not found" >&2; exit 1; }
tables() { awk -F'\t' -v d="$1" 'NR > 1 { printf "%s/compaction_%s.tsv ", d, $1 }' "$1/compaction_summary.tsv"; }
for v in main narrow; do
  case $v in main) src="$R/paper-scale"; o="$out";; narrow) src="$R/paper-scale/narrow"; o="$out/narrow";; esac
  mkdir -p "$o/analysis"
  # shellcheck disable=SC2046 # one word per table
  "$build/dilato-compaction" --out "$o/analysis" --cycles 1000 $(tables "$src") > "$o/analysis/compaction.out" 2>&1 ||
    { cat "$o/analysis/compaction.out" >&2; exit 1; }
done
a="$out/analysis"
# the summaries: the first campaign's rows, each replaced by the row of its run's own folder
# (results/paper-scale/RUN/, a run analysed again from its regenerated series) where there is one
merge() { # TABLE: the top-level table, its runs that have a folder with this table replaced
  runs=$(for f in "$R"/paper-scale/dT*/"$1"; do [ -f "$f" ] && basename "$(dirname "$f")"; done | tr '\n' ' ')
  { awk -F'\t' -v runs=" $runs" 'NR == 1 || index(runs, " " $1 " ") == 0' "$R/paper-scale/$1"
    for f in "$R"/paper-scale/dT*/"$1"; do [ -f "$f" ] && tail -n +2 "$f"; done; } > "$a/$1"
}
merge profile_summary.tsv
merge msd_fits.tsv
for f in "$R"/paper-scale/dT*/profile_dr_*.tsv "$R"/paper-scale/dT*/profile_sigma_*.tsv; do [ -f "$f" ] && cp "$f" "$a/"; done
cp "$R"/paper-scale/widths/profile_dr_L*.tsv "$a/"
cp "$a/dilato.gp" "$out/narrow/analysis/dilato.gp"
SKIP=20 FIGS="1 2 4" PACKINGS="$R/paper-scale/packing_scatter.tsv" PACKINGS_COLUMN=L30 FIG2B=dT1e-2 \
  WIDTHS_SUMMARY="$R/paper-scale/widths/profile_summary.tsv $R/targeted/widths-all.tsv" \
  WIDTHS_LABEL="L = 25, 40, 60: 1000 cycles at 3 ΔT_c|targeted: 10–30 cycles" \
  sh "$here/plot.sh" "$out" 7500 30 25000 "dT1e-5 dT1.87e-5 dT6e-5 dT1.87e-4" dT2.5e-3 \
    "dT1e-2 L25-1000 L40-1000 L60-1000 dT5.6e-4 dT1e-3 dT2.5e-3 dT5e-3" dT5e-3 \
    "dT5.6e-4 dT1e-3 dT2.5e-3 dT5e-3 dT1e-2" ""
SKIP=20 FIGS="1" PACKINGS="$R/paper-scale/packing_scatter.tsv" PACKINGS_COLUMN=L15 \
  sh "$here/plot.sh" "$out/narrow" 3750 15 25000 "kn1e4-dT7.637e-5 kn1e4-dT2.291e-4 kn1e4-dT7.637e-4" \
    kn1e4-dT7.637e-3 "" "" "" ""
echo "redraw-committed: $out/png/fig1.png fig2.png fig4.png, $out/narrow/png/fig1.png"
