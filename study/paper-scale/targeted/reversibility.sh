#!/bin/sh
# reversibility.sh — targeted runs of docs/paper-scale.md ("Departures"): is the 3 ΔT_c
# column arrested because deep contacts never reach their Coulomb cap, or because the
# cycles became reversible? `dilato mobilisation` (docs/analysis.md §8) on states of the
# campaign, each continued with its own physics (a branch with nothing changed continues
# the run bit for bit):
#   final   the last state (cycle 1000) of every finished `default` point: 4 cycles of 20
#           samples (mobilised contacts and irreversibility per slice; the mean distance
#           of the grains from where they were after 1, 2, 3 and 4 cycles: a drift grows
#           as the cycles, a random walk as their root, a limit cycle of period 2 falls
#           back every other cycle)
#   scan    the last state of `default` p000 (1000 cycles at 1e-5, elastic, φ unchanged:
#           the deposited packing) cycled at each amplitude of SCAN: 5 cycles unmeasured
#           (the branch's transient), then 4 measured: where does a cycle stop coming back?
#   family  the same for every finished point of the Fig. 1c families (`family-*`), each
#           continued with its own scene (its contact law), ΔT/ΔT_c from that law
#   widths  the same for every finished point of the `widths` sweep (other column widths,
#           each continued with its own scene)
#   extra   any run folders given in EXTRA ("NAME=RUN_DIR:AMPLITUDE ..."), as `final`
#           (the targeted loose.sh branches, say)
# KINDS picks some of "final family widths extra scan" (default: all five); KINDS=plot redraws the
# plot of an existing OUT/summary.tsv.
# About 4 s of one core per cycle of the paper scene: 16 s a final state, 36 s an
# amplitude of the scan (10 by default).
#   study/paper-scale/targeted/reversibility.sh CAMPAIGN_DIR BUILD_DIR [OUT_DIR]
# BUILD_DIR holds a dilato with the mobilisation command (0.3 or later). Writes
# OUT/summary.tsv (one row per measurement) and OUT/NAME/ the command's tables.
set -eu
camp=${1:?usage: reversibility.sh CAMPAIGN_DIR BUILD_DIR [OUT_DIR]}
b=${2:?usage: reversibility.sh CAMPAIGN_DIR BUILD_DIR [OUT_DIR]}
out=${3:-out/reversibility}
here=$(cd "$(dirname "$0")" && pwd)
"$b/dilato" mobilisation --help > /dev/null 2>&1 || { echo "reversibility.sh: $b/dilato has no mobilisation command" >&2; exit 1; }
mkdir -p "$out"; out=$(cd "$out" && pwd)
SCAN=${SCAN:-"1e-5 3e-5 6e-5 1e-4 1.87e-4 3e-4 5.6e-4 1e-3 2.5e-3 5e-3"}
pts="$camp/runs/default/points"

# scene NAME SOURCE AMPLITUDE CYCLES [BASE]: BASE (default: the campaign's branch.cfg; a
# family point's own scene.cfg, for its contact law) from SOURCE at AMPLITUDE for CYCLES
scene() {
  base=${5:-$here/../branch.cfg}
  sed -e "s|from = \"[^\"]*\";|from = \"$2\";|" -e "s/amplitude = [^;]*;/amplitude = $3;/" \
      -e "s/cycles = [0-9]*;/cycles = $4;/" "$base" > "$out/$1.cfg"
  grep -q "\"$2\"" "$out/$1.cfg" || { echo "reversibility.sh: $base has no grains.from to replace" >&2; exit 1; }
}
# ΔT_c of a scene's contact law, 2 g sqrt(μ / (k_n k_t)) (unit mass, R = 1/2: dl_compaction_dtc)
dtc_of() {
  cfg=$(grep -v '^[[:space:]]*#' "$1")
  kn=$(echo "$cfg" | sed -n 's/.*kn = \([^;]*\);.*/\1/p' | head -1)
  kt=$(echo "$cfg" | sed -n 's/.*kt = \([^;]*\);.*/\1/p' | head -1)
  mu=$(echo "$cfg" | sed -n 's/.*[^_]mu = \([^;]*\);.*/\1/p' | head -1)
  awk -v a="$kn" -v b="$kt" -v m="$mu" 'BEGIN { printf "%.6g", 2 * 9.81 * sqrt(m / (a * b)) }'
}
# band NAME LO HI: irreversibility of the grains starting in LO <= h < HI (depth if HI < 0)
band() {
  awk -F'\t' -v lo="$2" -v hi="$3" 'NR > 2 && $11 > 0 {
      h = $1 + 0; d = $3 + 0
      if ((hi >= 0 && h >= lo && h < hi) || (hi < 0 && d >= 0 && d < lo)) { n += $12 * $11; e += $13 * $11 } }
    END { if (e > 0) printf "%.4g", n / e; else printf "nan" }' "$out/$1/mobilisation_profile.tsv"
}
nets() { sed -n "s/.*mean distance from the first measured cycle's start: \([0-9.e+-]*\) d/\1/p" "$out/$1.txt" | tr '\n' '\t' | sed 's/\t$//'; }
whole() { sed -n 's/.*largest excursion within it = \([0-9.e+-]*\).*/\1/p' "$out/$1.txt"; }
mobil() { sed -n 's/.*fully mobilised (m >= [0-9.]*): \([0-9.e+-]*\) of grain-grain.*/\1/p' "$out/$1.txt"; }

KINDS=${KINDS:-final family widths extra scan}
[ "$KINDS" = plot ] || echo "kind	name	source	amplitude	dT_over_dTc	from_cycle	irreversibility	irr_bottom_0_50d	irr_middle_100_150d	irr_top_20d	mobilised_fraction	net_1_d	net_2_d	net_3_d	net_4_d" > "$out/summary.tsv"
measure() { # KIND NAME SOURCE AMPLITUDE START_CYCLE SKIP [BASE]
  n=$2; c0=$5; skip=$6
  scene "$n" "$3" "$4" $((c0 + skip + 4)) ${7:-}
  dTc=$(dtc_of "$out/$n.cfg")
  "$b/dilato" mobilisation "$out/$n.cfg" --skip "$skip" --cycles 4 --samples 20 --out "$out/$n" > "$out/$n.txt"
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$1" "$n" "$3" "$4" "$(awk -v a="$4" -v c="$dTc" 'BEGIN { printf "%.3g", a / c }')" \
    $((c0 + skip)) "$(whole "$n")" "$(band "$n" 0 50)" "$(band "$n" 100 150)" "$(band "$n" 20 -1)" "$(mobil "$n")" \
    "$(nets "$n")" >> "$out/summary.tsv"
  tail -1 "$out/summary.tsv"
}
last_cycle() { "$b/dilato" status "$1" 2>/dev/null | sed -n 's/.*cycle \([0-9]*\)\/.*/\1/p' | head -1; }
amp_of() { grep -v '^[[:space:]]*#' "$1/scene.cfg" | sed -n 's/.*amplitude = \([^;]*\);.*/\1/p' | head -1; }

has() { case " $KINDS " in *" $1 "*) return 0;; esac; return 1; }
finished() { [ "$(cut -d' ' -f1 "$1/exit" 2>/dev/null)" = 0 ]; }
for p in "$pts"/p*; do
  has final || break
  finished "$p" || continue
  measure final "final_$(basename "$p")" "$p" "$(amp_of "$p")" 1000 0
done
# the family and widths points, each continued with its own scene
for p in "$camp"/runs/family-*/points/p* "$camp"/runs/widths/points/p*; do
  sw=$(basename "$(dirname "$(dirname "$p")")")
  kind=family; [ "$sw" = widths ] && kind=widths
  has $kind && finished "$p" || continue
  measure $kind "final_${sw#family-}_$(basename "$p")" "$p" "$(amp_of "$p")" 1000 0 "$p/scene.cfg"
done
for e in ${EXTRA:-}; do
  has extra || break
  name=${e%%=*}; rest=${e#*=}; dir=${rest%:*}; amp=${rest##*:}
  c=$(sed -n 's/^cycle = //p' "$dir/status.txt")
  measure extra "$name" "$dir" "$amp" "$c" 0
done
src="$pts/p000"
if has scan && finished "$src"; then
  for a in $SCAN; do measure scan "scan_$a" "$src" "$a" 1000 5; done
fi

# the plot: irreversibility vs ΔT/ΔT_c, the scan per band and the final states
command -v gnuplot > /dev/null 2>&1 || { echo "reversibility.sh: no gnuplot: $out/summary.tsv only"; exit 0; }
# points Y: the plot clauses of the measured states, one per kind the table holds (a kind
# with no row gets no key entry); Y a column, or `ratio` (distance after 4 / after 1 cycle)
points() {
  y=$1; [ "$y" = ratio ] && y='($15 / $12)'
  for k in "final|6|3|#2471a3|after 1000 cycles (default runs)" \
           "family|8|2.5|#16a085|other families (Fig. 1c), after 1000 cycles" \
           "extra|4|2.5|#e67e22|denser preparations, after 200 cycles" \
           "widths|12|2.5|#8e44ad|other widths (L = 25-60), after 1000 cycles"; do
    cut -f1 "$out/summary.tsv" | grep -qx "${k%%|*}" || continue
    echo "$k" | awk -F'|' -v y="$y" '{ printf ", \"\" using (strcol(1) eq \"%s\" ? $5 : 1/0):%s with points pt %s ps %s lw 2 lc rgb \"%s\" title \"%s\"",
                                        $1, y, $2, $3, $4, $5 }'
  done
}
cat > "$out/reversibility.gp" <<GP
set terminal pngcairo size 900,1000 font "DejaVu Sans,12" enhanced
set output "$out/reversibility.png"
set datafile separator "\t"
set multiplot layout 2,1 title "How much of a cycle does not come back (paper scene: N = 7500, L = 30 unless keyed)"
set logscale xy
set format x "10^{%T}"; set format y "10^{%T}"
set xrange [0.03:100]
set grid
set arrow 1 from 1, graph 0 to 1, graph 1 nohead dt 2 lc rgb "#888888"
set key bottom right box opaque font ",10"
set yrange [1e-9:1]
set ylabel "net displacement over a cycle / largest excursion"
set title "(a) irreversibility of a cycle"
plot "$out/summary.tsv" using (strcol(1) eq "scan" ? \$5 : 1/0):8 with linespoints pt 7 lc rgb "#c0392b" title "scan from the elastic state: bottom 0-50 d", \\
     "" using (strcol(1) eq "scan" ? \$5 : 1/0):9 with linespoints pt 5 lc rgb "#27ae60" title "scan: middle 100-150 d", \\
     "" using (strcol(1) eq "scan" ? \$5 : 1/0):10 with linespoints pt 9 lc rgb "#d35fbc" title "scan: top 20 d", \\
     "" using (strcol(1) eq "scan" ? \$5 : 1/0):7 with linespoints pt 13 lw 2 lc rgb "#000000" title "scan: whole column"$(points 7)
set yrange [1e-3:10]
set xlabel "ΔT / ΔT_c"
set ylabel "distance after 4 cycles / after 1 cycle"
set title "(b) drift (4), random walk (2) or return every other cycle (<< 1)"
set key bottom left box opaque font ",10"
set arrow 2 from graph 0, first 4 to graph 1, first 4 nohead dt 3 lc rgb "#888888"
set arrow 3 from graph 0, first 2 to graph 1, first 2 nohead dt 3 lc rgb "#888888"
plot "$out/summary.tsv" using (strcol(1) eq "scan" ? \$5 : 1/0):(\$15 / \$12) with linespoints pt 13 lw 2 lc rgb "#000000" title "scan from the elastic state"$(points ratio)
unset multiplot
GP
gnuplot "$out/reversibility.gp" && echo "reversibility.sh: $out/reversibility.png"
