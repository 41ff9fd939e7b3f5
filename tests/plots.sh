#!/bin/sh
# plots.sh ANALYSIS_DIR SOURCE_DIR — what the analysis tools' gnuplot scripts (*.gp,
# written with or without gnuplot) draw, on the quick example's analysis
# (tests/quick_example.sh): the faults of 0.2.0's plots, one check each.
. "$(dirname "$0")/lib.sh"
a=$1 src=$2
cd "$a" || fail "cannot enter $a"
dl_work=$(pwd)
sect() { sed -n "/^set output '$2'/,/^set output /p" "$1"; } # one plot of a script
# compaction_master: a y range of its own (one run alone is 1 by construction: gnuplot
# made a 0.99..1.01 axis of it), and the note when every run is its own reference
m=$(sect compaction.gp compaction_master.png)
echo "$m" | grep -q "^set yrange \[-\{0,1\}[0-9.e-]*:[0-9.e+-]*\]" || fail "compaction_master: no y range: $(echo "$m" | grep yrange)"
runs=$(($(wc -l < compaction_summary.tsv) - 1))
[ "$runs" -gt 1 ] || echo "$m" | grep -q "ratio is 1 by construction" || fail "compaction_master: one run and no note"
# hot map: a key entry per window and no colour bar for a few windows; key not above the title
h=$(sect hotspots_series.gp hot_series.png)
nw=$(($(wc -l < hotspots_series.tsv) - 1))
if [ "$nw" -le 8 ]; then
  echo "$h" | grep -q "unset colorbox" || fail "hot_series: a colour bar for $nw windows"
  [ "$(echo "$h" | grep -o "window from cycle" | wc -l)" -eq "$nw" ] || fail "hot_series: not one key entry per window"
fi
! echo "$h" | grep -q "set key outside top" || fail "hot_series: key above the title"
# hotspots per window: no curve of rattlers lying on the x axis
if [ -z "$(awk -F'\t' 'NR > 1 && $16 > 0' hotspots_series.tsv)" ]; then
  ! grep -q "using 14:16" hotspots_series.gp || fail "hotspots_series: the all-zero rattler curve on the x axis"
  grep -q "none in any window" hotspots_series.gp || fail "hotspots_series: no word on the rattlers"
fi
# msd_master (Fig. 4): the x axis has its unit
sect msd_fits.gp msd_master.png | grep -q "^set xlabel '(h ΔT / L)⁴ k_n d \[m d/τ²\]'" || fail "msd_master: x label without unit"
grep -q "k_n d \[m d/τ²\]" "$src/study/paper-scale/figures/plot.sh" || fail "Fig. 4 (study/paper-scale/figures/plot.sh): x label without unit"
# profile_Hhc: the y range is the values' (an explicit number), not one error bar's
sect profile.gp profile_Hhc.png | grep -q "^set yrange \[0:[0-9.e+]*\]" || fail "profile_Hhc: y range: $(sect profile.gp profile_Hhc.png | grep yrange)"
# profile_hc: no key entry for a kind of run that is not there
det=$(awk -F'\t' 'NR > 1 && $17 + $18 == 0' profile_summary.tsv | wc -l)
und=$(awk -F'\t' 'NR > 1 && $17 + $18 > 0' profile_summary.tsv | wc -l)
hc=$(sect profile.gp profile_hc.png)
[ "$det" -gt 0 ] || ! echo "$hc" | grep -q "runs (bars" || fail "profile_hc: a key entry 'runs' with no point"
[ "$und" -gt 0 ] || ! echo "$hc" | grep -q "not determined" || fail "profile_hc: a key entry 'not determined' with no point"
# profile_sigma: no plateau drawn below an undetermined h_c^(σ) (it was a vertical tail)
for t in profile_sigma_*.tsv; do
  run=${t#profile_sigma_}; run=${run%.tsv}
  hcs=$(awk -F'\t' -v r="$run" 'NR > 1 && $1 == r && $18 == 1 { print $7 }' profile_summary.tsv)
  [ -n "$hcs" ] || continue
  tail=$(awk -F'\t' -v hc="$hcs" 'NR > 1 && $1 < hc && $3 != "nan"' "$t" | wc -l)
  [ "$tail" -eq 0 ] || fail "profile_sigma ($run): $tail fit values below the undetermined h_c^(σ) = $hcs"
done
# trajectory: more grains than 12 line colours: no colour repeats
for g in trajectory_*.gp; do
  n=$(sed -n 's/^plot for \[k=0:\([0-9]*\)\].*/\1/p' "$g")
  [ -n "$n" ] && [ "$n" -ge 12 ] && grep -q "lt (k % 12)" "$g" && fail "$g: $((n + 1)) grains in 12 repeating colours"
done
# pdf: the terminal is noenhanced: no "10^k" printed as is
! grep -q "10^" pdf_*.gp || fail "pdf: '10^' printed literally: $(grep -o "[^']*10^[^']*" pdf_*.gp | head -1)"
grep -q "10^k" "$src/study/paper-scale/figures/plot.sh" && fail "study/paper-scale/figures/plot.sh: '10^k' in a label (noenhanced terminal)"
echo "plots.sh: ok"
