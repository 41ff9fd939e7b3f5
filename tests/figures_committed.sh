#!/bin/sh
# figures_committed.sh — study/paper-scale/figures/redraw-committed.sh on the committed paper-scale
# tables: its compaction summaries must repeat the committed ones byte for byte (the
# regime, the step share and every other column: a change of dilato-compaction that moves
# a committed verdict fails here), and it must draw the four PNGs; claims-from-tables.sh
# must give the arrested bottom of claim 9 and the slopes of claim 13 the docs state.
#   usage: figures_committed.sh SOURCE_DIR BUILD_DIR OUT_DIR
. "$(dirname "$0")/lib.sh"
src=${1:?usage: figures_committed.sh SOURCE_DIR BUILD_DIR OUT_DIR}; build=${2:?}; out=${3:?}
R="$src/study/paper-scale/results/paper-scale"
nbad=0
# every check runs; the test fails at the end if one did not hold
bad() { echo "$dl_name: FAIL: $*" >&2; nbad=$((nbad + 1)); }
dl_workdir "$out"
sh "$src/study/paper-scale/figures/redraw-committed.sh" "$build" "$out" ||
  fail "redraw-committed.sh"
cmp "$out/analysis/compaction_summary.tsv" "$R/compaction_summary.tsv" || bad "paper-scale compaction_summary.tsv differs from the committed one"
cmp "$out/narrow/analysis/compaction_summary.tsv" "$R/narrow/compaction_summary.tsv" || bad "narrow compaction_summary.tsv differs from the committed one"
cmp "$out/analysis/compaction_spread.tsv" "$R/compaction_spread.tsv" || bad "paper-scale compaction_spread.tsv differs from the committed one"
for f in png/fig1.png png/fig2.png png/fig4.png narrow/png/fig1.png; do
  [ "$(head -c 4 "$out/$f" 2>/dev/null | od -An -c | tr -d ' ')" = "211PNG" ] || bad "$out/$f missing or not a PNG"
done
# the verdicts docs/paper-scale.md reads off the summary (claims 2 and 3)
reg() { awk -F'\t' -v r="$1" 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next } $1 == r { print $(c["regime"]) }' "$out/analysis/compaction_summary.tsv"; }
[ "$(reg dT1.87e-4)" = undecided ] || bad "dT1.87e-4: regime $(reg dT1.87e-4), the docs say undecided"
for r in dT5.6e-4 dT1e-3 dT2.5e-3 dT5e-3 dT1e-2; do
  [ "$(reg "$r")" = continuous ] || bad "$r: regime $(reg "$r"), the docs say continuous"
done
# the arithmetic figures of merit of the table of claims (claims 3, 9, 13) from the same tables
cl=$(sh "$src/study/paper-scale/figures/claims-from-tables.sh") || bad "claims-from-tables.sh failed"
echo "$cl" | awk -F'\t' '$1 == "steady-dT5e-3/msd_fits.tsv" && $3 == "0-50" { f = ($5 < 0.3 && $7 < 0.5) } END { exit !f }' ||
  bad "claim 9: the steady 27 dT_c bottom band is not arrested (alpha1 < 0.3, alpha2 < 0.5) as the docs say"
echo "$cl" | awk -F'\t' '$1 == "msd_fits.tsv" && $2 ~ /^dT/ && NF == 4 { n++; if ($4 < -1.5) k++ } END { exit !(n == 4 && k == 4) }' ||
  bad "claim 13: a slope of log D vs log sigma_yy is not below -1.5, as the docs say"
[ $nbad = 0 ] || fail "$nbad check(s) of the committed tables did not hold"
echo "figures_committed: ok"
