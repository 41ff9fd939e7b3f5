#!/bin/sh
# plot.sh — draw OUT/png/fig1.png … fig5.png from the analysis tables of run.sh.
#   usage: plot.sh OUT N L S FIG1A FIG1B "FIG2 runs" FIG3 "FIG4 runs" "FIG5 runs (3, 1, 0.1 dT_c)"
# Called by run.sh; rerun it alone to restyle the figures without rerunning anything.
set -e
out=$1; N=$2; L=$3; S=$4; F1A=$5; F1B=$6; F2=$7; F3=$8; F4=$9; shift 9; F5=$1
a="$out/analysis"; p="$out/png"; g="$out/gp"
mkdir -p "$p" "$g"
scale="N = $N, L = $L, $S steps/cycle"
val() { awk -F'\t' -v r="$1" -v c="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == c) k = i; next }
                                         $1 == r { print $k; exit }' "$3"; }
head_() {
  cat <<EOF
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {
  set terminal pngcairo size $1 font 'Sans,9' noenhanced
} else {
  set terminal png size $1 noenhanced
}
set datafile separator '\t'
set datafile missing 'nan'
set output '$2'
EOF
}
colors="#d62728 #ff7f0e #2ca02c #17becf #1f77b4 #9467bd #e377c2"
col() { echo "$colors" | tr ' ' '\n' | sed -n "${1}p"; }

# ---- Fig. 1: compaction ---------------------------------------------------------------
# dphi_p of a family (runs with that k_t): dphi of its lowest amplitude (1 if the family is absent)
pfam() { awk -F'\t' -v kt="$1" 'NR > 1 && $4 == kt && (m == "" || $7 < m) { m = $7; d = $10 }
                                END { print (d != "" && d > 0) ? d : 1 }' "$a/compaction_summary.tsv"; }
{
  head_ "1000,720" "$p/fig1.png"
  cat <<EOF
set multiplot layout 2,2 title 'Fig. 1 — compaction under thermal cycling ($scale)'
set key top left
set xlabel 'n [cycles]'; set ylabel 'phi - phi0'
set title '(a) dT = $(val "$F1A" amplitude "$a/compaction_summary.tsv"): $(val "$F1A" regime "$a/compaction_summary.tsv")'
plot '$a/compaction_$F1A.tsv' using 2:4 with steps lw 1.5 lc rgb '#1f77b4' title '$F1A'
set title '(b) dT = $(val "$F1B" amplitude "$a/compaction_summary.tsv"): $(val "$F1B" regime "$a/compaction_summary.tsv")'
plot '$a/compaction_$F1B.tsv' using 2:4 with lines lw 1.5 lc rgb '#d62728' title '$F1B'
set title '(c) dphi after $(val "$F1B" n_cycles "$a/compaction_summary.tsv") cycles vs dT/dT_c'
set logscale x; set xlabel 'dT / dT_c'; set ylabel 'dphi = phi(n) - phi0'
set arrow from 1, graph 0 to 1, graph 1 nohead dt 2
plot '$a/compaction_summary.tsv' using 7:(\$4 == 33000 ? \$10 : NaN) with linespoints pt 7 title 'k_t = 3.3e4, mu = 0.3 (dT_c = 1.87e-4)', \
     '' using 7:(\$4 == 3300 ? \$10 : NaN) with points pt 2 ps 1.5 lw 2 title 'k_t = 3300, mu = 0.3 (dT_c = 5.9e-4)'
set title '(d) dphi / dphi_p, dphi_p = dphi of the lowest dT of each family (paper Fig. 1c)'
set logscale y; set ylabel 'dphi / dphi_p'
plot '$a/compaction_summary.tsv' using 7:(\$4 == 33000 ? \$10 / $(pfam 33000) : NaN) with linespoints pt 7 title 'k_t = 3.3e4', \
     '' using 7:(\$4 == 3300 ? \$10 / $(pfam 3300) : NaN) with points pt 2 ps 1.5 lw 2 title 'k_t = 3300'
unset multiplot
EOF
} > "$g/fig1.gp"

# ---- Fig. 2: displacement and stress profiles -----------------------------------------
{
  head_ "1000,720" "$p/fig2.png"
  echo "set multiplot layout 2,2 title 'Fig. 2 — profiles along the column ($scale)'"
  echo "set title '(a) mean displacement per cycle; dashed: h_c^(dT)'; set logscale x; set format x '1e%T'; set key bottom right"
  echo "set xlabel 'delta r [d]'; set ylabel 'h [d]'"
  i=0; cmd="plot"; arrows=""
  for r in $F2; do
    i=$((i + 1)); c=$(col $i); hc=$(val "$r" hc_dr_d "$a/profile_summary.tsv")
    arrows="$arrows set arrow from graph 0, first $hc to graph 1, first $hc nohead dt 2 lc rgb '$c';"
    cmd="$cmd '$a/profile_dr_$r.tsv' using 3:1 with linespoints pt 7 ps 0.5 lc rgb '$c' title '$r',"
  done
  echo "$arrows"; echo "${cmd%,}"; echo "unset arrow; unset logscale; set format x '%g'"
  hs=$(val "$F1B" hc_sigma_d "$a/profile_summary.tsv")
  echo "set title '(b) sigma_yy, $F1B; dashed: h_c^(sigma) = $hs'"
  echo "set xlabel 'sigma_yy [m/tau^2] (compressive > 0)'; set ylabel 'h [d]'; set key top right"
  echo "set arrow from graph 0, first $hs to graph 1, first $hs nohead dt 2"
  echo "plot '$a/profile_sigma_$F1B.tsv' using 2:1 with linespoints pt 7 ps 0.5 lc rgb '#d62728' title '$F1B'"
  echo "unset arrow"
  echo "set title '(c) h_c^(dT) vs h_c^(sigma), runs with dT > dT_c; line: slope 1'; set key bottom right"
  Hm=$(awk -F'\t' 'NR > 1 && $5 > m { m = $5 } END { print int(m + 1) }' "$a/profile_summary.tsv")
  echo "set xlabel 'h_c^(sigma) [d]'; set ylabel 'h_c^(dT) [d]'"
  echo "plot [0:$Hm][0:$Hm] '$a/profile_summary.tsv' using (\$2 > 1.87e-4 ? \$7 : NaN):6 with points pt 7 title 'runs', x with lines lc rgb 'black' title 'slope 1'"
  echo "set title '(d) H - h_c vs L (a single width here); line: 2.5 L (paper)'"
  echo "set xlabel 'L [d]'; set ylabel 'H - h_c [d]'"
  echo "plot [0:$((2 * L))][0:*] '$a/profile_summary.tsv' using (\$2 > 1.87e-4 ? \$3 : NaN):8 with points pt 7 title 'H - h_c^(dT)', '' using (\$2 > 1.87e-4 ? \$3 : NaN):9 with points pt 6 title 'H - h_c^(sigma)', 2.5 * x with lines lc rgb 'black' title '2.5 L'"
  echo "unset multiplot"
} > "$g/fig2.gp"

# ---- Fig. 3: MSD, exponents, a trajectory, P(dx) ------------------------------------
H3=$(val "$F3" H_d "$a/profile_summary.tsv")
msd="$a/msd_$F3.tsv"
ncol=$(head -1 "$msd" | awk -F'\t' '{ print NF }')
{
  head_ "1000,760" "$p/fig3.png"
  echo "set multiplot layout 2,2 title 'Fig. 3 — local dynamics at $F3 ($scale)'"
  echo "set title '(a) <dx^2>(tau) per slice of 1 d (bottom red … top pink)'; set logscale xy; set key top left font ',7'"
  echo "set xlabel 'tau [cycles]'; set ylabel '<dx^2> [d^2]'; set format y '%.0e'"
  cmd="plot"; i=0
  for f in 0.05 0.25 0.45 0.65 0.85 0.97; do
    i=$((i + 1))
    k=$(head -1 "$msd" | awk -F'\t' -v H="$H3" -v f="$f" '{ best = 2; bd = 1e9
      for (j = 2; j <= NF; j++) { h = $j; sub(/^msd_h/, "", h); sub(/_d2$/, "", h)
        d = h - f * H; if (d < 0) d = -d; if (d < bd) { bd = d; best = j } } print best }')
    hname=$(head -1 "$msd" | cut -f"$k" | sed 's/^msd_h//; s/_d2$//')
    cmd="$cmd '$msd' using 1:$k with linespoints pt 7 ps 0.4 lc rgb '$(col $i)' title 'h = $hname',"
  done
  echo "${cmd%,}"; echo "unset logscale; set format y '%g'"
  echo "set title '(b) MSD exponents alpha1 (short lags) and alpha2 (long lags)'; set key top left font ',9'"
  echo "set xlabel 'h [d]'; set ylabel 'alpha'"
  echo "plot [0:*][-0.5:2] '$a/msd_fits.tsv' using (strcol(1) eq '$F3' ? \$5 : NaN):7 with linespoints pt 7 ps 0.6 lc rgb 'black' title 'alpha1', '' using (strcol(1) eq '$F3' ? \$5 : NaN):9 with linespoints pt 5 ps 0.6 lc rgb 'grey50' title 'alpha2', 1 with lines dt 2 lc rgb 'black' notitle"
  tid=$(awk -F'\t' 'NR == 2 { print $1; exit }' "$a/trajectory_$F3.tsv")
  echo "set title '(c) trajectory of grain $tid (mid-column), x - x0 vs y - y0'; set size ratio -1"
  echo "set xlabel 'x - x0 [d]'; set ylabel 'y - y0 [d]'"
  echo "plot '$a/trajectory_$F3.tsv' using (\$1 == $tid ? \$6 : NaN):(\$1 == $tid ? \$7 : NaN) with lines lc rgb '#1f77b4' notitle"
  echo "set size noratio"
  echo "set title '(d) sigma P(dx/sigma), one cycle; curves shifted by 10 (bottom to top)'; set logscale y; set key top right font ',7'"
  echo "set xlabel 'dx / sigma'; set ylabel 'sigma P (shifted)'; set format y '1e%T'"
  pc=$(head -1 "$a/pdf_$F3.tsv" | awk -F'\t' '{ print NF - 2 }')
  cmd="plot [-6:6][1e-4:*]"
  for j in $(seq 2 "$pc"); do
    nm=$(head -1 "$a/pdf_$F3.tsv" | cut -f"$j" | sed 's/^sigmaP_h//')
    cmd="$cmd '$a/pdf_$F3.tsv' using 1:(\$$j > 0 ? \$$j * 10**($j - 2) : NaN) with points pt 7 ps 0.6 lc rgb '$(col $((j - 1)))' title 'h = $nm',"
  done
  gi=$((pc + 1)); ei=$((pc + 2))
  cmd="$cmd '$a/pdf_$F3.tsv' using 1:$gi with lines lc rgb 'black' title 'Gaussian', '' using 1:(\$$ei * 10**($pc - 2)) with lines dt 2 lc rgb 'black' title 'exponential'"
  echo "$cmd"
  echo "unset multiplot"
} > "$g/fig3.gp"

# ---- Fig. 4: D sigma_yy vs (h dT / L)^4 k_n d --------------------------------------
{
  head_ "900,700" "$p/fig4.png"
  echo "set multiplot title 'Fig. 4 — diffusion coefficient rescaled by the pressure ($scale)'"
  echo "set origin 0, 0; set size 1, 0.95"
  echo "set logscale xy; set key bottom right; set format xy '1e%T'"
  echo "set xlabel '(h dT / L)^4 k_n d'; set ylabel 'D |sigma_yy| [d^2/cycle . m/tau^2]'"
  cmd="plot"; i=0
  for r in $F4; do
    i=$((i + 1))
    cmd="$cmd '$a/msd_fits.tsv' using (strcol(1) eq '$r' && \$11 > 0 ? \$15 : NaN):16 with points pt 7 ps 0.7 lc rgb '$(col $((i + 2)))' title '$r',"
  done
  echo "${cmd%,}"
  echo "set origin 0.1, 0.5; set size 0.42, 0.4; unset key; set format x '%g'"
  echo "set logscale y; unset logscale x; set xlabel 'h [d]' offset 0,0.5; set ylabel 'D [d^2/cycle]' offset 1,0; set title 'inset: D vs h' offset 0,-0.7"
  echo "set object 1 rectangle from graph 0, graph 0 to graph 1, graph 1 behind fc rgb 'white' fs solid noborder"
  cmd="plot"; i=0
  for r in $F4; do
    i=$((i + 1))
    cmd="$cmd '$a/msd_fits.tsv' using (strcol(1) eq '$r' && \$11 > 0 ? \$5 : NaN):11 with linespoints pt 7 ps 0.4 lc rgb '$(col $((i + 2)))' title '$r',"
  done
  echo "${cmd%,}"
  echo "unset multiplot"
} > "$g/fig4.gp"

# ---- Fig. 5: hot spots --------------------------------------------------------------
{
  head_ "1000,640" "$p/fig5.png"
  echo "set multiplot layout 1,3 title 'Fig. 5 — hot grains (displacement over 5 cycles > 5 x mean), colour = window ($scale)'"
  echo "set size ratio -1; unset key; set palette defined (0 '#2166ac', 0.5 '#f7b600', 1 '#b2182b'); unset colorbox"
  echo "set xlabel 'x [d]'; set ylabel 'h [d]'"
  lab="(a) 3 dT_c
(b) dT_c
(c) 0.1 dT_c"
  i=0
  for r in $F5; do
    i=$((i + 1)); t=$(echo "$lab" | sed -n "${i}p")
    nh=$(awk -F'\t' 'NR > 1 { n++ } END { print n + 0 }' "$a/hot_$r.tsv")
    nw=$(awk -F'\t' 'NR > 1 && $4 > 0 { n++ } END { print n + 0 }' "$a/hotspots_$r.tsv")
    nwin=$(awk -F'\t' 'NR > 1 { n++ } END { print n + 0 }' "$a/hotspots_$r.tsv")
    printf 'set title "%s\\n%s"\n' "$t ($r)" "$nh hot grains, in $nw of $nwin windows"
    Hr=$(awk -F'\t' -v r="$r" '$1 == r { print int($5 + 2) }' "$a/profile_summary.tsv")
    echo "plot [0:$L][0:$Hr] '$out/analysis/all/frame_$r.tsv' using 4:5:(0.5) with circles lc rgb 'grey80' fs solid 0.5 noborder, '$a/hot_$r.tsv' using 3:4:(0.5):1 with circles lc palette fs solid 0.9 noborder"
  done
  echo "unset multiplot"
} > "$g/fig5.gp"

for k in 1 2 3 4 5; do
  gnuplot "$g/fig$k.gp" > "$g/fig$k.log" 2>&1 || { echo "plot.sh: gnuplot failed on fig$k (see $g/fig$k.log)" >&2; cat "$g/fig$k.log" >&2; exit 1; }
done
