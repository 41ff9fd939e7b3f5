#!/bin/sh
# plot.sh — draw OUT/png/fig1.png … fig5.png from the analysis tables of run.sh.
#   usage: plot.sh OUT N L S FIG1A FIG1B "FIG2 runs" FIG3 "FIG4 runs" "FIG5 runs"
#   (Fig. 5: one panel per run, titled by its ΔT / ΔT_c; run.sh gives 3, 1 and 0.1 ΔT_c)
#   WIDTHS_SUMMARY=FILE adds the runs of another profile_summary.tsv (other widths) to Fig. 2(d);
#   WIDTHS_LABEL names them in its title (default: the folder of FILE).
# Called by run.sh; rerun it alone to restyle the figures without rerunning anything.
# FIGS (default "1 2 3 4 5") picks the figures drawn.
# Style comes from OUT/analysis/dilato.gp, the preamble the analysis tools write and load
# (terminal, fonts, colours, key, 1e%T log ticks): one look for the tools and the figures.
set -e
out=$1; N=$2; L=$3; S=$4; F1A=$5; F1B=$6; F2=$7; F3=$8; F4=$9; shift 9; F5=$1
a="$out/analysis"; p="$out/png"; g="$out/gp"
mkdir -p "$p" "$g"
[ -s "$a/dilato.gp" ] || { echo "plot.sh: $a/dilato.gp missing: run the analysis tools first" >&2; exit 1; }
scale="N = $N, L = $L, $S steps/cycle"
val() { awk -F'\t' -v r="$1" -v c="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == c) k = i; next }
                                         $1 == r { print $k; exit }' "$3"; }
cs="$a/compaction_summary.tsv"
# FIGS="1 3" draws only those figures (the others' tables need not exist)
figs=${FIGS:-1 2 3 4 5}
want() { case " $figs " in *" $1 "*) return 0;; esac; return 1; }
# "ΔT = 2.5e-3" (and k_t, μ when they are not the default family's) for a run name
lab() { awk -F'\t' -v r="$1" 'NR > 1 && $1 == r { printf "ΔT = %s%s%s", $2, ($4 != 33000 ? ", k_t = " $4 : ""),
                                                   ($5 != 0.3 ? ", μ = " $5 : ""); exit }' "$cs"; }
# ΔT / ΔT_c of a run, 2 significant digits
xdc() { awk -F'\t' -v r="$1" 'NR > 1 && $1 == r { printf "%.2g", $7; exit }' "$cs"; }
head_() {
  cat <<EOF
dl_size = '$1'
dl_font = 'Sans,10'
load '$a/dilato.gp'
set output '$2'
EOF
}

# ---- Fig. 1: compaction ---------------------------------------------------------------
# the summary sorted by family, then ΔT/ΔT_c, so that each family's line runs left to right
css="$g/compaction_summary_sorted.tsv"
{ head -1 "$cs"; tail -n +2 "$cs" | sort -t "$(printf '\t')" -k17,17n -k7,7g; } > "$css"
res=$(awk -F'\t' 'NR > 1 && $20 == "noise_bound" { n++ } END { print n + 0 }' "$cs")
# families with no run below 0.5 ΔT_c have no low-amplitude limit: not in panel (d)
nolow=$(awk -F'\t' 'NR > 1 && $22 != "" && $22 >= 0.5 && !seen[$17]++ { n++ } END { print n + 0 }' "$cs")
# gnuplot refuses a log plot with no point at all: count what (c) and (d) will draw
n_c=$(awk -F'\t' 'NR > 1 && $10 > 0 { n++ } END { print n + 0 }' "$cs")
n_d=$(awk -F'\t' 'NR > 1 && !($22 >= 0.5) && $21 > 0 { n++ } END { print n + 0 }' "$cs")
[ "$n_c" -gt 0 ] || fam_c="NaN notitle"
[ "$n_d" -gt 0 ] || fam_d="NaN notitle"
yr_c=""; [ "$n_c" -gt 0 ] || yr_c="set yrange [1e-6:1e-2]; set label 2 'no run compacts' at graph 0.5, graph 0.5 center"
yr_d=""; [ "$n_d" -gt 0 ] || yr_d="set yrange [0.1:10]; set label 2 'nothing to normalise' at graph 0.5, graph 0.5 center"
nolow_t=""   # (gnuplot reads \n in the title as a new line)
[ "$nolow" = 0 ] || nolow_t="\\nnot drawn: $nolow famil$([ "$nolow" = 1 ] && echo y || echo ies) without a run below 0.5 ΔT_c"
# one curve per material family (k_n, k_t, μ: columns 3-5 of compaction_summary.tsv), in the
# order of the table; its key gives the family and its ΔT_c. Δφ <= 0 has no place on a log
# axis: the title of (c) counts those runs (their values are in the table).
famsel() { echo "(\$3 == $1 && \$4 == $2 && \$5 == $3"; }
fam_c=""; fam_d=""; i=0
for f in $(awk -F'\t' 'NR > 1 && !seen[$3 FS $4 FS $5]++ { print $3 ":" $4 ":" $5 ":" $6 }' "$cs"); do
  kn=${f%%:*}; r=${f#*:}; kt=${r%%:*}; r=${r#*:}; mu=${r%%:*}; dtc=${r#*:}
  c=$(famsel "$kn" "$kt" "$mu"); lt=$((5 + 2 * i)); pt=$((7 + 2 * i)); i=$((i + 1))
  t=$(awk -v a="$kn" -v b="$kt" -v m="$mu" -v d="$dtc" 'function c(v,  s) { s = sprintf("%g", v); if (length(s) > 5) s = sprintf("%.2g", v)
                                                              sub(/e\+0*/, "e", s); sub(/e-0*/, "e-", s); return s }
                                                            function e(v,  s) { s = sprintf("%.2e", v); sub(/e-0*/, "e-", s); return s }
    BEGIN { printf "k_n %s, k_t %s, μ %s: ΔT_c %s", c(a), c(b), c(m), e(d) }')
  [ -n "$fam_c" ] && fam_c="$fam_c, " && fam_d="$fam_d, "
  fam_c="$fam_c'$css' using 7:($c && \$10 > 0 ? \$10 : NaN)):16 with yerrorlines lt $lt pt $pt title '$t'"
  fam_d="$fam_d'$css' using 7:($c && !(\$22 >= 0.5) && strcol(20) eq 'dphi_p' && \$21 > 0 ? \$21 : NaN)) with linespoints lt $lt pt $pt notitle, '' using 7:($c && !(\$22 >= 0.5) && strcol(20) eq 'noise_bound' && \$21 > 0 ? \$21 : NaN)) with points lt $lt pt $((pt - 1)) ps 1.2 notitle"
done
nonpos=$(awk -F'\t' 'NR > 1 && !($10 > 0) { n++; s = s (s ? ", " : "") sprintf("%.2g", $7) } END {
  print (n ? n " run(s) with Δφ <= 0 not drawn (ΔT/ΔT_c = " s ")" : "every run compacts") }' "$cs")
{
  head_ "1000,760" "$p/fig1.png"
  cat <<EOF
set multiplot layout 2,2 title 'Fig. 1 — compaction under thermal cycling ($scale)'
unset key
set xlabel 'n [cycles]'; set ylabel 'φ − φ0'
set title '(a) $(lab "$F1A") = $(xdc "$F1A") ΔT_c: $(val "$F1A" regime "$cs")'
plot '$a/compaction_$F1A.tsv' using 2:4 with steps lt 1 lw 1.5 notitle
set title '(b) $(lab "$F1B") = $(xdc "$F1B") ΔT_c: $(val "$F1B" regime "$cs")'
plot '$a/compaction_$F1B.tsv' using 2:4 with lines lt 2 lw 1.5 notitle
set title "(c) Δφ after $(val "$F1B" n_cycles "$cs") cycles, per material family (bars: noise of Δφ)\n$nonpos"
set key top left reverse Left font ',8' samplen 2
@LOGX; @LOGY; set xlabel 'ΔT / ΔT_c'; set ylabel 'Δφ = φ(n) − φ0'; set xrange [*<0.05:2<*]; set autoscale yfix; set offsets 0, 0, graph 0.55, graph 0.05
set arrow 1 from 1, graph 0 to 1, graph 1 nohead dt 2 lc rgb 'black'
set label 1 'ΔT_c' at 1, graph 0.06 offset 0.5,0
$yr_c
plot $fam_c
unset label 2
set title "(d) Δφ / Δφ_p, Δφ_p: each family's lowest ΔT (paper Fig. 1c)\n$( [ "$res" -gt 0 ] && echo "open: Δφ_p below its noise, Δφ / (3 σ_p) = lower bound" || echo "Δφ_p above its noise in every family")$nolow_t"
set offsets 0, 0, graph 0.05, graph 0.05; set autoscale y
unset key; set ylabel 'Δφ / Δφ_p'; set yrange [*<0.3:*]
$yr_d
plot $fam_d
unset multiplot
EOF
} > "$g/fig1.gp"

if want 2; then
# ---- Fig. 2: displacement and stress profiles -----------------------------------------
ps="$a/profile_summary.tsv"
{
  head_ "1000,760" "$p/fig2.png"
  echo "set multiplot layout 2,2 title 'Fig. 2 — profiles along the column ($scale)'"
  echo "set title '(a) δr [d] per cycle (x axis); lines: two-regime fit, dashed: h_c^(ΔT)'; @LOGX; set key outside bottom center horizontal maxrows 2 font ',7'; set bmargin 5"
  echo "unset xlabel; set ylabel 'h [d]'"
  i=0; cmd="plot"; arrows=""
  for r in $F2; do
    i=$((i + 1)); hc=$(val "$r" hc_dr_d "$ps"); ex=$(val "$r" dr_exponent_below "$ps")
    [ "$hc" = nan ] || arrows="$arrows set arrow from graph 0, first $hc to graph 1, first $hc nohead dt 2 lt $i;"
    cmd="$cmd '$a/profile_dr_$r.tsv' using 3:1 with points lt $i title '$(lab "$r"): h_c = $(printf '%.0f' "$hc") d, δr ∝ h^$(printf '%.2f' "$ex")', '' using 4:1 with lines lt $i lw 2 notitle,"
  done
  echo "$arrows"; echo "${cmd%,}"; echo "unset arrow; @NOLOG"
  hs=$(val "$F1B" hc_sigma_d "$ps"); echo "set key inside top right vertical maxrows auto font ',9'; set bmargin"
  lj=$(val "$F1B" janssen_lambda_d "$ps")
  echo "set title '(b) σ_yy at $(lab "$F1B"); dashed: h_c^(σ) = $(printf '%.0f' "$hs") d'"
  echo "set xlabel 'σ_yy [m/τ²] (compressive > 0)'; set ylabel 'h [d]'; set key top right"
  echo "set arrow from graph 0, first $hs to graph 1, first $hs nohead dt 2 lt 2"
  echo "plot '$a/profile_sigma_$F1B.tsv' using 2:1 with points lt 2 title 'σ_yy', '' using 3:1 with lines lt 2 lw 2 title 'plateau + slope fit', '' using 4:1 with lines lt 11 lw 1.5 dt 4 title 'Janssen, λ = $(printf '%.0f' "${lj:-nan}") d = $(awk -v l="${lj:-nan}" -v L="$L" 'BEGIN { printf "%.2f", l / L }') L'"
  echo "unset arrow"
  echo "set title '(c) h_c^(ΔT) vs h_c^(σ), runs with ΔT > ΔT_c; bars: fit intervals'; set key bottom right vertical"
  Hm=$(awk -F'\t' 'NR > 1 && $5 > m { m = $5 } END { print int(m + 1) }' "$ps")
  echo "set xlabel 'h_c^(σ) [d]'; set ylabel 'h_c^(ΔT) [d]'"
  echo "plot [0:$Hm][0:$Hm] '$ps' using (\$2 > 1.87e-4 && \$17 + \$18 == 0 ? \$7 : NaN):6:14:15:10:11 with xyerrorbars lt 1 pt 7 title 'runs', '' using (\$2 > 1.87e-4 && \$17 + \$18 > 0 ? \$7 : NaN):6:14:15:10:11 with xyerrorbars lt 8 pt 6 title 'an h_c not determined', x with lines lt 11 title 'slope 1'"
  # WIDTHS_SUMMARY: a profile_summary.tsv of runs at other widths (the targeted widths runs)
  wx=""; wt="a single width here"; Lx=$L
  if [ -n "${WIDTHS_SUMMARY:-}" ] && [ -s "$WIDTHS_SUMMARY" ]; then
    wt="open: other widths, ${WIDTHS_LABEL:-$(basename "$(dirname "$WIDTHS_SUMMARY")")}"
    wx=", '$WIDTHS_SUMMARY' using 3:9 with points lt 2 pt 4 notitle, '' using (\$24 == 0 ? \$3 : NaN):19 with points lt 3 pt 8 notitle"
    Lx=$(awk -F'\t' -v L="$L" 'NR > 1 && $3 > L { L = $3 } END { print L }' "$WIDTHS_SUMMARY")
  fi
  echo "set title '(d) H − h_c vs L ($wt); line: 2.5 L (paper)'"
  echo "set xlabel 'L [d]'; set ylabel 'H − h_c [d]'"
  echo "plot [0:$((2 * Lx))][0:*] '$ps' using (\$2 > 1.87e-4 ? \$3 : NaN):8 with points lt 1 pt 7 title 'H − h_c^(ΔT)', '' using (\$2 > 1.87e-4 ? \$3 : NaN):9 with points lt 2 pt 5 title 'H − h_c^(σ)', '' using (\$2 > 1.87e-4 && \$24 == 0 ? \$3 : NaN):19 with points lt 3 pt 9 title 'Janssen λ'$wx, 2.5 * x with lines lt 11 title '2.5 L'"
  echo "unset multiplot"
} > "$g/fig2.gp"
fi

if want 3; then
# ---- Fig. 3: MSD, exponents, a trajectory, P(Δx) ------------------------------------
H3=$(val "$F3" H_d "$ps")
msd="$a/msd_$F3.tsv"
{
  head_ "1000,800" "$p/fig3.png"
  echo "set multiplot layout 2,2 title 'Fig. 3 — local dynamics at $(lab "$F3") ($scale)'"
  echo "set title '(a) ⟨Δx²⟩(τ) per slice of 1 d, bottom (red) to top (pink)'; @LOGXY; set key top left font ',8'"
  echo "set xlabel 'τ [cycles]'; set ylabel '⟨Δx²⟩ [d²]'; set autoscale xfix"
  echo "set palette defined (0 '#d62728', 0.2 '#ff7f0e', 0.4 '#bcbd22', 0.6 '#2ca02c', 0.8 '#1f77b4', 1 '#e377c2'); unset colorbox; set cbrange [0:1]"
  cmd="plot"
  for f in 0.05 0.25 0.45 0.65 0.85 0.97; do
    k=$(head -1 "$msd" | awk -F'\t' -v H="$H3" -v f="$f" '{ best = 2; bd = 1e9
      for (j = 2; j <= NF; j++) { h = $j; sub(/^msd_h/, "", h); sub(/_d2$/, "", h)
        d = h - f * H; if (d < 0) d = -d; if (d < bd) { bd = d; best = j } } print best }')
    hname=$(head -1 "$msd" | cut -f"$k" | sed 's/^msd_h//; s/_d2$//')
    cmd="$cmd '$msd' using 1:$k with lines lw 2 lc palette frac $f title 'h = $hname d',"
  done
  echo "${cmd%,}"; echo "@NOLOG; set autoscale"
  echo "set title '(b) MSD exponents α1 (short lags) and α2 (long lags)'; set key top left font ',9'"
  echo "set xlabel 'h [d]'; set ylabel 'α'"
  echo "plot [0:*][-0.2:2.2] '$a/msd_fits.tsv' using (strcol(1) eq '$F3' ? \$5 : NaN):7:8 with yerrorbars lt 11 pt 7 ps 0.5 title 'α1', '' using (strcol(1) eq '$F3' ? \$5 : NaN):9:10 with yerrorbars lt 8 pt 5 ps 0.5 title 'α2', 1 with lines dt 2 lt 11 notitle"
  tid=$(awk -F'\t' 'NR == 2 { print $1; exit }' "$a/trajectory_$F3.tsv")
  echo "set title '(c) trajectory of grain $tid (mid-column)'; set size ratio -1; unset key"
  # two or three x tics over the trajectory's own span (a fixed step overprints at one scale and
  # squeezes the panel at another)
  xt=$(awk -F'\t' -v id="$tid" 'NR > 1 && $1 == id { if (n++ == 0 || $6 < lo) lo = $6; if (n == 1 || $6 > hi) hi = $6 }
        END { s = (hi - lo) / 2; if (!(s > 0)) s = 0.1; p = exp(log(10) * int(log(s) / log(10) - (s < 1))); m = s / p
              print p * (m <= 2 ? 2 : m <= 5 ? 5 : 10) }' "$a/trajectory_$F3.tsv")
  echo "set xlabel 'x − x0 [d]'; set ylabel 'y − y0 [d]'; set xtics $xt"
  echo "plot '$a/trajectory_$F3.tsv' using (\$1 == $tid ? \$6 : NaN):(\$1 == $tid ? \$7 : NaN) with lines lt 1 notitle"
  echo "set size noratio; set xtics autofreq"
  echo "set title '(d) σ P(Δx/σ) over one cycle, band k shifted by 10^k'; @LOGY; set key top left font ',8'"
  echo "set xlabel 'Δx / σ'; set ylabel 'σ P (shifted)'"
  pc=$(head -1 "$a/pdf_$F3.tsv" | awk -F'\t' '{ print NF - 2 }')
  gi=$((pc + 1)); ei=$((pc + 2))
  cmd="plot [-6:6][1e-4:*]"
  for j in $(seq 2 "$pc"); do
    nm=$(head -1 "$a/pdf_$F3.tsv" | cut -f"$j" | sed 's/^sigmaP_h//')
    cmd="$cmd '$a/pdf_$F3.tsv' using 1:(\$$j > 0 ? \$$j * 10**($j - 2) : NaN) with points lt $((j - 1)) title 'h = $nm d', '' using 1:(\$$gi * 10**($j - 2)) with lines lt $((j - 1)) lw 1 notitle, '' using 1:(\$$ei * 10**($j - 2)) with lines lt $((j - 1)) lw 1 dt 2 notitle,"
  done
  cmd="$cmd NaN with lines lt 11 title 'Gaussian', NaN with lines lt 11 dt 2 title 'exponential'"
  echo "$cmd"
  echo "unset multiplot"
} > "$g/fig3.gp"
fi

if want 4; then
# ---- Fig. 4: D sigma_yy vs (h ΔT / L)^4 k_n d --------------------------------------
{
  head_ "900,700" "$p/fig4.png"
  echo "set multiplot title 'Fig. 4 — diffusion coefficient rescaled by the pressure ($scale)'"
  echo "set origin 0, 0; set size 1, 0.95"
  echo "@LOGXY; set key bottom right"
  echo "set offsets 0, 0, graph 0.7, 0   # room above the data for the inset (upper left)"
  echo "set xlabel '(h ΔT / L)⁴ k_n d'; set ylabel 'D · |σ_yy| [d²/cycle · m/τ²]'"
  cmd="plot"; i=0
  for r in $F4; do
    i=$((i + 1))
    cmd="$cmd '$a/msd_fits.tsv' using (strcol(1) eq '$r' && \$17 == 1 ? \$15 : NaN):16 with points lt $i title '$(lab "$r")',"
  done
  echo "${cmd%,}"
  echo "set origin 0.1, 0.5; set size 0.42, 0.4; unset key; set format x '% h'; unset grid; set offsets 0, 0, 0, 0"
  echo "set logscale y; unset logscale x; set xlabel 'h [d]' offset 0,0.5; set ylabel 'D [d²/cycle]' offset 1,0; set title 'inset: D vs h (resolved slices)' offset 0,-0.7"
  echo "set object 1 rectangle from graph 0, graph 0 to graph 1, graph 1 behind fc rgb 'white' fs solid noborder"
  cmd="plot"; i=0
  for r in $F4; do
    i=$((i + 1))
    cmd="$cmd '$a/msd_fits.tsv' using (strcol(1) eq '$r' && \$17 == 1 ? \$5 : NaN):11 with linespoints lt $i ps 0.4 notitle,"
  done
  echo "${cmd%,}"
  echo "unset multiplot"
} > "$g/fig4.gp"
fi

if want 5; then
# ---- Fig. 5: hot spots --------------------------------------------------------------
cmax=$(for r in $F5; do awk -F'\t' 'NR > 1 { print $14 }' "$a/hotspots_$r.tsv"; done | sort -g | tail -1)
{
  # a column H/L tall in each panel: taller pictures for taller columns
  Hm5=$(for r in $F5; do val "$r" H_d "$ps"; done | sort -g | tail -1)
  h5=$(awk -v H="${Hm5:-50}" -v L="$L" 'BEGIN { r = H / L; print (r > 6 ? 1000 : 700) }')
  head_ "1100,$h5" "$p/fig5.png"
  echo "set size ratio -1; set key outside bottom center vertical font ',8'; set bmargin 6"
  echo "set xtics $(awk -v L="$L" 'BEGIN { s = L / 4; p = exp(log(10) * int(log(s) / log(10))); m = s / p; print p * (m <= 2 ? 2 : m <= 5 ? 5 : 10) }')"
  echo "set cbrange [0:${cmax:-1}]; set cblabel 'cycle of the window'; unset colorbox"
  echo "set xlabel 'x [d]'; set ylabel 'h [d]'"
  n5=$(echo $F5 | wc -w)
  echo "set multiplot layout 1,$n5 title 'Fig. 5 — hot grains: displacement over 5 cycles > 5 × mean ($scale)'"
  i=0
  for r in $F5; do
    i=$((i + 1)); t="($(echo abcdef | cut -c$i)) $(xdc "$r") ΔT_c"
    nh=$(awk -F'\t' 'NR > 1 && $7 != "rattler" { n++ } END { print n + 0 }' "$a/hot_$r.tsv")
    nr=$(awk -F'\t' 'NR > 1 && $7 == "rattler" { n++ } END { print n + 0 }' "$a/hot_$r.tsv")
    nw=$(awk -F'\t' 'NR > 1 && $4 > 0 { n++ } END { print n + 0 }' "$a/hotspots_$r.tsv")
    nwin=$(awk -F'\t' 'NR > 1 { n++ } END { print n + 0 }' "$a/hotspots_$r.tsv")
    printf 'set title "%s\\n%s"\n' "$t, $(lab "$r")" "$nh hot grains in $nw of $nwin windows"
    [ $i = "$n5" ] && echo "set colorbox vertical user origin graph 1.05, graph 0.2 size graph 0.06, graph 0.6"
    Hr=$(awk -F'\t' -v r="$r" '$1 == r { print int($5 + 2) }' "$ps")
    echo "plot [0:$L][0:$Hr] '$a/all/frame_$r.tsv' using 4:5:(0.5) with circles lc rgb 'grey85' fs solid 0.5 noborder notitle, '$a/hot_$r.tsv' using (strcol(7) ne 'rattler' ? \$3 : NaN):4:(0.5):6 with circles lc palette fs solid 0.9 noborder title 'hot (colour: cycle)', '' using (strcol(7) eq 'rattler' ? \$3 : NaN):4:(0.5) with circles lc rgb 'black' lw 1.5 title 'rattlers as mobile: $nr'"
  done
  echo "unset multiplot"
} > "$g/fig5.gp"
fi

for k in $figs; do
  gnuplot "$g/fig$k.gp" > "$g/fig$k.log" 2>&1 || { echo "plot.sh: gnuplot failed on fig$k (see $g/fig$k.log)" >&2; cat "$g/fig$k.log" >&2; exit 1; }
done
