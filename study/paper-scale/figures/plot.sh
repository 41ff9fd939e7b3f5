#!/bin/sh
# plot.sh — draw OUT/png/fig1.png … fig5.png from the analysis tables of run.sh.
#   usage: plot.sh OUT N L S "FIG1A runs" FIG1B "FIG2 runs" FIG3 "FIG4 runs" "FIG5 runs"
#   (Fig. 1a: every run given, on one axis; Fig. 5: one panel per run, titled by its
#   ΔT / ΔT_c; run.sh gives 3, 1 and 0.1 ΔT_c)
#   PACKINGS=FILE (a packing_scatter.tsv: run, column, ..., sd_log10) draws, in Fig. 1c/d,
#   the scatter of log10 Δφ between packings as a bar around the runs it names;
#   PACKINGS_COLUMN keeps only its rows of that column (e.g. L30).
#   SKIP (default 20) and the runs' cycle count name the window of Figs. 2–5 in their titles.
#   WIDTHS_SUMMARY="FILE ..." adds the runs of other profile_summary.tsv files (other widths)
#   to Fig. 2(c) and (d), one symbol per file; WIDTHS_LABEL="label|label" names them in the
#   key (default: the folder of each FILE).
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
# the same from the first of several tables that has the run (each with its own header)
valany() { r=$1; c=$2; shift 2; for t in "$@"; do [ -s "$t" ] || continue
  v=$(awk -F'\t' -v r="$r" -v c="$c" 'FNR == 1 { k = 0; for (i = 1; i <= NF; i++) if ($i == c) k = i; next }
                                      $1 == r && k { print $k; exit }' "$t"); [ -n "$v" ] && { echo "$v"; return; }; done; }
skip=${SKIP:-20}
# "cycles 20–1000": the window of a run's frames after the skipped ones
win() { n=$(val "$1" n_cycles "$a/compaction_summary.tsv"); [ -n "$n" ] && echo "cycles $skip–$n" || echo "cycles from $skip on"; }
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
# the scatter between packings (PACKINGS): x, ΔT, Δφ of the run and Δφ × 10^(∓ sd of log10 Δφ)
pk="$g/packing_bars.tsv"; pk_c="NaN notitle"; pk_d="NaN notitle"
if [ -n "${PACKINGS:-}" ] && [ -s "$PACKINGS" ]; then
  awk -F'\t' -v col="${PACKINGS_COLUMN:-}" 'FNR == 1 { next } FILENAME == ARGV[1] { if (col == "" || $2 == col) { sd[$1] = $10; np[$1] = $7; nc[$1] = $6 }; next }
    ($1 in sd) && $10 > 0 && sd[$1] != "nan" { printf "%s\t%s\t%s\t%.6g\t%.6g\t%s\t%s\n", $7, $2, $10, $10 / 10 ^ sd[$1], $10 * 10 ^ sd[$1], np[$1], nc[$1] }' \
    "$PACKINGS" "$cs" > "$pk"
  if [ -s "$pk" ]; then
    pk_c="'$pk' using 1:3:4:5 with yerrorbars lc rgb '#888888' lw 4 pt 0 title 'packings: ± 1 sd of log10 Δφ'"
    pk_d="'$pk' using 2:3:4:5 with yerrorbars lc rgb '#888888' lw 4 pt 0 notitle"
  fi
fi
# Fig. 1(d): Δφ/Δφ_p where some family resolves its Δφ_p; where none does, the ratio cannot be
# formed, and (d) shows the comparison the data support instead: Δφ against the bare ΔT
nres=$(awk -F'\t' 'NR > 1 && $20 == "dphi_p" && !($22 >= 0.5) { n++ } END { print n + 0 }' "$cs")
fam_t=""; i=0
for f in $(awk -F'\t' 'NR > 1 && !seen[$3 FS $4 FS $5]++ { print $3 ":" $4 ":" $5 }' "$cs"); do
  kn=${f%%:*}; r=${f#*:}; kt=${r%%:*}; mu=${r#*:}
  c=$(famsel "$kn" "$kt" "$mu"); lt=$((5 + 2 * i)); pt=$((7 + 2 * i)); i=$((i + 1))
  [ -n "$fam_t" ] && fam_t="$fam_t, "
  fam_t="$fam_t'$css' using 2:($c && \$10 > 0 ? \$10 : NaN)):16 with yerrorlines lt $lt pt $pt notitle"
done
# Fig. 1(a): the runs given, on one axis in units of 1e-6, each with its regime
f1a=""; i=0
for r in $F1A; do
  i=$((i + 1))
  [ -n "$f1a" ] && f1a="$f1a, "
  f1a="$f1a'$a/compaction_$r.tsv' using 2:(\$4 * 1e6) with steps lt $i lw 1.5 title '$(xdc "$r") ΔT_c: $(val "$r" regime "$cs") (steps carry $(printf '%.2f' "$(val "$r" step_share "$cs")"))'"
done
{
  head_ "1000,760" "$p/fig1.png"
  cat <<EOF
set multiplot layout 2,2 title 'Fig. 1 — compaction under thermal cycling ($scale)'
unset key
set xlabel 'n [cycles]'; set ylabel 'φ − φ0'
set title "(a) at and below ΔT_c (the paper: 1e-5); regime by the share of the increase\ncarried by steps (docs/analysis.md: jumps ≥ 0.5, continuous < 0.25)"
set key top left font ',8' samplen 2
set ylabel 'φ − φ0 [1e-6]'
plot $f1a
unset key; set ylabel 'φ − φ0'
set title '(b) $(lab "$F1B") = $(xdc "$F1B") ΔT_c: $(val "$F1B" regime "$cs") (steps carry $(printf '%.2f' "$(val "$F1B" step_share "$cs")"))'
plot '$a/compaction_$F1B.tsv' using 2:4 with lines lt 2 lw 1.5 notitle
set title "(c) Δφ after $(val "$F1B" n_cycles "$cs") cycles, per family (bars: noise of Δφ; grey: scatter\nbetween 3–4 packings after 100–300 cycles, where measured)\n$nonpos"
set key top left reverse Left font ',8' samplen 2
@LOGX; @LOGY; set xlabel 'ΔT / ΔT_c'; set ylabel 'Δφ = φ(n) − φ0'; set xrange [*<0.05:2<*]; set autoscale yfix; set offsets 0, 0, graph 0.55, graph 0.05
set arrow 1 from 1, graph 0 to 1, graph 1 nohead dt 2 lc rgb 'black'
set label 1 'ΔT_c' at 1, graph 0.06 offset 0.5,0
$yr_c
plot $fam_c, $pk_c
unset label 2
EOF
  if [ "$nres" -gt 0 ]; then
    cat <<EOF
set title "(d) Δφ / Δφ_p, Δφ_p: each family's lowest ΔT (paper Fig. 1c)\n$( [ "$res" -gt 0 ] && echo "open: Δφ_p below its noise, Δφ / (3 σ_p) = lower bound" || echo "Δφ_p above its noise in every family")$nolow_t"
set offsets 0, 0, graph 0.05, graph 0.05; set autoscale y
unset key; set ylabel 'Δφ / Δφ_p'; set yrange [*<0.3:*]
$yr_d
plot $fam_d
EOF
  else
    cat <<EOF
set title "(d) Δφ against the bare ΔT (colours as in c): no family resolves\nits Δφ_p at a low amplitude, so the paper's Δφ/Δφ_p is not drawn"
set offsets 0, 0, graph 0.55, graph 0.05; set autoscale yfix
unset key; unset arrow 1; unset label 1; set xlabel 'ΔT'; set ylabel 'Δφ = φ(n) − φ0'; set xrange [*:*]
plot $fam_t, $pk_d
EOF
  fi
  echo "unset multiplot"
} > "$g/fig1.gp"

if want 2; then
# ---- Fig. 2: displacement and stress profiles -----------------------------------------
ps="$a/profile_summary.tsv"
{
  head_ "1000,760" "$p/fig2.png"
  echo "set multiplot layout 2,2 title 'Fig. 2 — profiles along the column ($scale)'"
  # the runs of (a) and (b) may be of other widths: their numbers from WIDTHS_SUMMARY too;
  # a run whose profile table is missing is left out and named in the title
  F2B=${FIG2B:-$F1B}
  miss=""; F2d=""
  for r in $F2; do if [ -s "$a/profile_dr_$r.tsv" ]; then F2d="$F2d $r"; else miss="$miss $r"; fi; done
  w2=""; [ -n "$F2d" ] && w2=$(win "$(echo $F2d | cut -d' ' -f1)")
  # printf, not echo: dash's echo would turn the \n gnuplot needs into a line break
  printf '%s\n' "set title \"(a) δr per cycle, $w2; lines: two-regime fit, dashed: h_c^(ΔT)$( [ -n "$miss" ] && printf '%s' "\\nno table here for:$miss")\"; @LOGX; set key inside top left vertical font ',7' samplen 1 spacing 0.9"
  echo "set xlabel 'δr [d per cycle]'; set ylabel 'h [d]'"
  i=0; cmd="plot"; arrows=""
  for r in $F2d; do
    i=$((i + 1)); hc=$(valany "$r" hc_dr_d "$ps" ${WIDTHS_SUMMARY:-}); ex=$(valany "$r" dr_exponent_below "$ps" ${WIDTHS_SUMMARY:-})
    Lr=$(valany "$r" width_d "$ps" ${WIDTHS_SUMMARY:-})
    [ "$hc" = nan ] || arrows="$arrows set arrow from graph 0, first $hc to graph 1, first $hc nohead dt 2 lt $i;"
    t=$(lab "$r"); [ -n "$t" ] || t="ΔT = $(valany "$r" amplitude "$ps" ${WIDTHS_SUMMARY:-})"
    cmd="$cmd '$a/profile_dr_$r.tsv' using 3:1 with points lt $i ps 0.6 title '$t, L = $Lr: h_c = $(printf '%.0f' "$hc") d, δr ∝ h^$(printf '%.2f' "$ex")', '' using 4:1 with lines lt $i lw 2 notitle,"
  done
  [ -n "$F2d" ] || cmd="set label 3 'no profile table' at graph 0.5, graph 0.5 center; plot [1e-6:1e-3][0:1] NaN notitle,"
  echo "$arrows"; echo "${cmd%,}"; echo "unset arrow; unset label 3; @NOLOG"
  if [ -s "$a/profile_sigma_$F2B.tsv" ]; then
    hs=$(valany "$F2B" hc_sigma_d "$ps" ${WIDTHS_SUMMARY:-}); lj=$(valany "$F2B" janssen_lambda_d "$ps" ${WIDTHS_SUMMARY:-})
    echo "set key inside top right vertical maxrows auto font ',9'"
    echo "set title '(b) σ_yy at $(lab "$F2B"), $(win "$F2B"); dashed: h_c^(σ) = $(printf '%.0f' "$hs") d'"
    echo "set xlabel 'σ_yy [m/τ²] (compressive > 0)'; set ylabel 'h [d]'; set key top right"
    echo "set arrow from graph 0, first $hs to graph 1, first $hs nohead dt 2 lt 2"
    echo "plot '$a/profile_sigma_$F2B.tsv' using 2:1 with points lt 2 title 'σ_yy', '' using 3:1 with lines lt 2 lw 2 title 'plateau + slope fit', '' using 4:1 with lines lt 11 lw 1.5 dt 4 title 'Janssen, λ = $(printf '%.0f' "${lj:-nan}") d = $(awk -v l="${lj:-nan}" -v L="$L" 'BEGIN { printf "%.2f", l / L }') L'"
    echo "unset arrow"
  else
    echo "set title '(b) σ_yy: no table here for $F2B'; set label 3 'no profile table' at graph 0.5, graph 0.5 center; plot [0:1][0:1] NaN notitle; unset label 3"
  fi
  # WIDTHS_SUMMARY: profile_summary.tsv files of runs at other widths, one symbol each
  wx=""; wxc=""; Lx=$L; k=0
  for wf in ${WIDTHS_SUMMARY:-}; do
    [ -s "$wf" ] || continue
    k=$((k + 1)); wl=$(echo "${WIDTHS_LABEL:-}" | cut -d'|' -f"$k"); [ -n "$wl" ] || wl=$(basename "$(dirname "$wf")")
    pa=$((2 + 2 * k)); pb=$((3 + 2 * k))
    # h_c^(ΔT) only from runs of >= 100 frames: δr of a few cycles after a deposition is
    # the transient, not the cycling's profile (the targeted widths runs have 10–30)
    wx="$wx, '$wf' using (\$16 >= 100 ? \$3 : NaN):8 with points lt 1 pt $pa ps 1.3 notitle, '' using 3:9 with points lt 2 pt $pa ps 1.3 notitle, '' using (\$24 == 0 ? \$3 : NaN):19 with points lt 3 pt $pa ps 1.3 notitle, NaN with points lt 11 pt $pa ps 1.3 title '$wl'"
    if awk -F'\t' 'NR > 1 && $16 >= 100 { f = 1 } END { exit !f }' "$wf"; then
      wxc="$wxc, '$wf' using (\$17 + \$18 == 0 && \$16 >= 100 ? \$7 : NaN):6:14:15:10:11 with xyerrorbars lt 2 pt $pa ps 1.3 title '$wl'"
    fi
    Lx=$(awk -F'\t' -v L="$Lx" 'NR > 1 && $3 > L { L = $3 } END { print L }' "$wf")
  done
  echo "set title '(c) h_c^(ΔT) vs h_c^(σ), runs above ΔT_c of >= 100 cycles; bars: fit intervals'; set key top left vertical font ',8'"
  # the axes span the heights drawn (upper ends of the intervals), not the columns
  Hm=$(cat "$ps" ${WIDTHS_SUMMARY:-} | awk -F'\t' '$1 != "run" && $16 >= 100 { for (k = 11; k <= 15; k += 4) if ($k + 0 > m) m = $k + 0 } END { print int(1.15 * m + 1) }')
  echo "set xlabel 'h_c^(σ) [d]'; set ylabel 'h_c^(ΔT) [d]'"
  echo "plot [0:$Hm][0:$Hm] '$ps' using (\$2 > 1.87e-4 && \$17 + \$18 == 0 ? \$7 : NaN):6:14:15:10:11 with xyerrorbars lt 1 pt 7 title 'L = $L, one run per ΔT', '' using (\$2 > 1.87e-4 && \$17 + \$18 > 0 ? \$7 : NaN):6:14:15:10:11 with xyerrorbars lt 8 pt 6 title 'an h_c not determined'$wxc, x with lines lt 11 title 'slope 1'"
  echo "set title '(d) H − h_c vs L; filled: L = $L, runs above ΔT_c; line: 2.5 L (paper)'"
  echo "set xlabel 'L [d]'; set ylabel 'H − h_c [d]'; set key top left font ',8'"
  echo "plot [0:$(awk -v L="$Lx" 'BEGIN { print int(1.15 * L + 1) }')][0:*] '$ps' using (\$2 > 1.87e-4 ? \$3 : NaN):8 with points lt 1 pt 7 title 'H − h_c^(ΔT)', '' using (\$2 > 1.87e-4 ? \$3 : NaN):9 with points lt 2 pt 5 title 'H − h_c^(σ)', '' using (\$2 > 1.87e-4 && \$24 == 0 ? \$3 : NaN):19 with points lt 3 pt 9 title 'Janssen λ'$wx, 2.5 * x with lines lt 11 title '2.5 L'"
  echo "unset multiplot"
} > "$g/fig2.gp"
fi

if want 3; then
# ---- Fig. 3: MSD, exponents, a trajectory, P(Δx) ------------------------------------
H3=$(val "$F3" H_d "$ps")
msd="$a/msd_$F3.tsv"
{
  head_ "1000,800" "$p/fig3.png"
  echo "set multiplot layout 2,2 title 'Fig. 3 — local dynamics at $(lab "$F3"), $(win "$F3") ($scale)'"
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
  echo "set title '(d) σ P(Δx/σ), lag 1 cycle, $(win "$F3"); band k up k decades'; @LOGY; set key top left font ',8'"
  echo "set xlabel 'Δx / σ'; set ylabel 'σ P (shifted)'"
  pc=$(head -1 "$a/pdf_$F3.tsv" | awk -F'\t' '{ print NF - 2 }')
  gi=$((pc + 1)); ei=$((pc + 2))
  cmd="plot [-6:6][1e-4:*]"
  for j in $(seq 2 "$pc"); do
    nm=$(head -1 "$a/pdf_$F3.tsv" | cut -f"$j" | sed 's/^sigmaP_h//')
    # the band's shape as dilato-pdf called it (docs/analysis.md §4)
    sh_=$(awk -F'\t' -v r="$F3" -v h="$nm" 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
                                            $1 == r && $(c["h_d"]) + 0 == h + 0 { print $(c["shape"]); exit }' "$a/pdf_summary.tsv" 2>/dev/null)
    cmd="$cmd '$a/pdf_$F3.tsv' using 1:(\$$j > 0 ? \$$j * 10**($j - 2) : NaN) with points lt $((j - 1)) title 'h = $nm d${sh_:+: $sh_}', '' using 1:(\$$gi * 10**($j - 2)) with lines lt $((j - 1)) lw 1 notitle, '' using 1:(\$$ei * 10**($j - 2)) with lines lt $((j - 1)) lw 1 dt 2 notitle,"
  done
  cmd="$cmd NaN with lines lt 11 title 'Gaussian', NaN with lines lt 11 dt 2 title 'exponential'"
  echo "$cmd"
  echo "unset multiplot"
} > "$g/fig3.gp"
fi

if want 4; then
# ---- Fig. 4: D sigma_yy vs (h ΔT / L)^4 k_n d --------------------------------------
# (a) the master plot over the range its resolved slices span, with the paper's law as a
# guide of slope 1 through their mean (in log); (b) D(h), the paper's inset, beside it
sel=$(for r in $F4; do printf '%s ' "$r"; done)
rng=$(awk -F'\t' -v runs=" $sel" 'NR > 1 && index(runs, " " $1 " ") && $17 == 1 && $15 > 0 && $16 > 0 {
        lx = log($15) / log(10); ly = log($16) / log(10); n++; sx += lx; sy += ly
        if (n == 1 || lx < x0) x0 = lx; if (n == 1 || lx > x1) x1 = lx; if (n == 1 || ly < y0) y0 = ly; if (n == 1 || ly > y1) y1 = ly }
      END { if (n) printf "%g %g %g %g %g", 10 ^ (x0 - 0.3), 10 ^ (x1 + 0.3), 10 ^ (y0 - 0.3), 10 ^ (y1 + 0.3), 10 ^ (sy / n - sx / n); else print "" }' "$a/msd_fits.tsv")
{
  head_ "1200,560" "$p/fig4.png"
  w4=$(win "$(echo $F4 | cut -d' ' -f1)")
  echo "set multiplot layout 1,2 title 'Fig. 4 — diffusion coefficient rescaled by the pressure, $w4 ($scale)'"
  echo "@LOGXY; set key top left font ',9'"
  echo "set xlabel '(h ΔT / L)⁴ k_n d [m d/τ²]'; set ylabel 'D · |σ_yy| [d²/cycle · m/τ²]'"
  if [ -n "$rng" ]; then
    set -- $rng
    echo "set xrange [$1:$2]; set yrange [$3:$4]"
    guide=", $5 * x with lines lt 11 dt 2 lw 2.5 title 'slope 1 (the paper: D σ_yy ∝ x)'"
  else
    guide=""; echo "set label 3 'no resolved slice' at graph 0.5, graph 0.5 center"
  fi
  echo "set title '(a) resolved slices (D > 2 standard errors)'"
  cmd="plot"; i=0
  for r in $F4; do
    i=$((i + 1))
    cmd="$cmd '$a/msd_fits.tsv' using (strcol(1) eq '$r' && \$17 == 1 ? \$15 : NaN):16 with points lt $i ps 0.6 title '$(lab "$r")',"
  done
  echo "${cmd%,}$guide"
  echo "unset label 3; set autoscale; unset logscale x; set logscale y; set format x '% h'"
  echo "set xlabel 'h [d]'; set ylabel 'D [d²/cycle]'; set title '(b) D vs h (the paper: inset, log-lin)'; unset key"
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
  echo "set size ratio -1; set key outside bottom center vertical font ',8'; set bmargin 7"
  # viridis (perceptually uniform, readable with the common colour-vision deficiencies),
  # its lightest yellow left out so that late windows stay visible on the grey packing
  echo "set palette defined (0 '#440154', 0.25 '#3b528b', 0.5 '#21918c', 0.75 '#5ec962', 1 '#b5de2b')"
  echo "set xtics $(awk -v L="$L" 'BEGIN { s = L / 4; p = exp(log(10) * int(log(s) / log(10))); m = s / p; print p * (m <= 2 ? 2 : m <= 5 ? 5 : 10) }')"
  echo "set cbrange [0:${cmax:-1}]; set cblabel 'cycle of the window'; unset colorbox"
  echo "set xlabel 'x [d]'; set ylabel 'h [d]'"
  n5=$(echo $F5 | wc -w)
  # fixed margins: the colour bar gets its own strip right of the last panel
  echo "set multiplot layout 1,$n5 margins screen 0.1, screen 0.86, screen 0.16, screen 0.88 spacing screen 0.05 title 'Fig. 5 — hot grains: displacement over 5 cycles > 5 × mean, $(win "$(echo $F5 | cut -d' ' -f1)") ($scale)'"
  i=0
  for r in $F5; do
    i=$((i + 1)); t="($(echo abcdef | cut -c$i)) $(xdc "$r") ΔT_c"
    nh=$(awk -F'\t' 'NR > 1 && $7 != "rattler" { n++ } END { print n + 0 }' "$a/hot_$r.tsv")
    nr=$(awk -F'\t' 'NR > 1 && $7 == "rattler" { n++ } END { print n + 0 }' "$a/hot_$r.tsv")
    nw=$(awk -F'\t' 'NR > 1 && $4 > 0 { n++ } END { print n + 0 }' "$a/hotspots_$r.tsv")
    nwin=$(awk -F'\t' 'NR > 1 { n++ } END { print n + 0 }' "$a/hotspots_$r.tsv")
    # three short lines: a panel is a narrow column, and a long line ran off the picture
    printf 'set title "%s\\n%s\\n%s"\n' "$t, $(lab "$r")" "$nh hot grains" "in $nw of $nwin windows"
    [ $i = "$n5" ] && echo "set colorbox vertical user origin screen 0.9, screen 0.3 size screen 0.02, screen 0.45; set cbtics font ',8'"
    Hr=$(awk -F'\t' -v r="$r" '$1 == r { print int($5 + 2) }' "$ps")
    echo "plot [0:$L][0:$Hr] '$a/all/frame_$r.tsv' using 4:5:(0.5) with circles lc rgb 'grey85' fs solid 0.5 noborder notitle, '$a/hot_$r.tsv' using (strcol(7) ne 'rattler' ? \$3 : NaN):4:(0.5):6 with circles lc palette fs solid 0.9 noborder title 'hot (colour: cycle)', '' using (strcol(7) eq 'rattler' ? \$3 : NaN):4:(0.5) with circles lc rgb 'black' lw 1.5 title 'rattlers as mobile: $nr'"
  done
  echo "unset multiplot"
} > "$g/fig5.gp"
fi

for k in $figs; do
  gnuplot "$g/fig$k.gp" > "$g/fig$k.log" 2>&1 || { echo "plot.sh: gnuplot failed on fig$k (see $g/fig$k.log)" >&2; cat "$g/fig$k.log" >&2; exit 1; }
done
