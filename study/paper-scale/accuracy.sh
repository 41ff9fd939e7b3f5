#!/bin/sh
# accuracy.sh — what accuracy costs, on the paper's observables.
#   study/paper-scale/accuracy.sh [CAMPAIGN_DIR] [OUT_DIR]
# Reads the finished points of the accuracy sweeps of a campaign (campaign.sh): 100 cycles
# at 3 and 13 Delta T_c from the default packing (seed 1) with S = 25000 (the reference),
# S = 75000 (the paper's) and dt = t_c/20 at the same cycle period (S = 10000), and from
# two more packings (seeds 2, 3) at S = 25000. For every observable it gives the
# difference between each setting and the reference next to the scatter between packings:
#   dphi(100)  packing fraction gained after 100 cycles (Fig. 1), absolute difference;
#   dr(h)      mean displacement per cycle per slice (Fig. 2a), RMS over the slices of
#              log10(dr / dr_ref), i.e. a typical factor;
#   alpha1(h)  short-lag MSD exponent per slice (Fig. 3b), RMS difference over the slices.
# The scatter is the same measure between the three packings, averaged over their pairs.
# A setting is "within scatter" for an observable when its difference is at most the
# scatter. Writes OUT_DIR/accuracy.tsv and OUT_DIR/accuracy.md (the table of
# docs/paper-scale.md); the analysis tables stay in OUT_DIR/analysis.
set -eu
dir=${1:-${DILATO_CAMPAIGN:-$HOME/dilato-campaign}}
out=${2:-$dir/accuracy}
bin=${BIN:-$dir/build}
here=$(cd "$(dirname "$0")" && pwd)
[ -x "$bin/dilato-compaction" ] || bin=$(cd "$here/../.." && pwd)/build
for t in compaction profile msd; do
  [ -x "$bin/dilato-$t" ] || { echo "accuracy: $bin/dilato-$t not found (BIN=folder of the analysis tools)" >&2; exit 1; }
done
mkdir -p "$out/series" "$out/analysis"
a="$out/analysis"

# name -> point folder: NAME = setting_amplitude
link() { # NAME SWEEP POINT
  p="$dir/runs/$2/points/$3"
  if [ "$(cut -d' ' -f1 "$p/exit" 2>/dev/null)" = 0 ]; then ln -sf "$p/series.h5" "$out/series/$1.h5"; echo "$1"; fi
}
runs=""
for amp in 5.6e-4:0 2.5e-3:1; do
  A=${amp%%:*}; k=${amp##*:}
  # accuracy-S: cross amplitude x S -> p000 (5.6e-4, 25000), p001 (5.6e-4, 75000), p002, p003
  runs="$runs $(link "ref_$A" accuracy-S p00$((2 * k))) $(link "S75000_$A" accuracy-S p00$((2 * k + 1)))"
  runs="$runs $(link "dt20_$A" accuracy-dt p00$k)"
  # accuracy-packings: cross source x amplitude -> p000 (seed 2, 5.6e-4), p001 (seed 2, 2.5e-3), p002, p003
  runs="$runs $(link "seed2_$A" accuracy-packings p00$k) $(link "seed3_$A" accuracy-packings p00$((2 + k)))"
done
set -- $runs
[ $# -gt 0 ] || { echo "accuracy: no finished accuracy point in $dir/runs" >&2; exit 1; }
files=""; for r in "$@"; do files="$files $out/series/$r.h5"; done
"$bin/dilato-compaction" --out "$a" --no-plot $files > "$a/compaction.out"
"$bin/dilato-profile" --out "$a" --no-plot --skip 20 $files > "$a/profile.out"
"$bin/dilato-msd" --out "$a" --no-plot --skip 20 --short 1:10 $files > "$a/msd.out"

# rate of each run (median of its progress lines), for the cost column
rate() { grep -o '[0-9.e+]* p-steps/s' "$(dirname "$(readlink "$out/series/$1.h5")")/run.log" 2>/dev/null |
         awk '$1 > 0 { print $1 }' | sort -g | awk '{ v[NR] = $1 } END { if (NR) print v[int((NR + 1) / 2)] }'; }

# one line per (observable, amplitude, setting): difference to ref, scatter between packings
awk -v a="$a" -v runs="$*" '
function load_phi(r,   f, line, n, c) { f = a "/compaction_" r ".tsv"; n = 0
  while ((getline line < f) > 0) { split(line, c, "\t"); if (c[1] != "frame") last = c[4] }
  close(f); return last }
function load_dr(r, arr,   f, line, c) { f = a "/profile_dr_" r ".tsv"
  while ((getline line < f) > 0) { split(line, c, "\t"); if (c[1] != "h_d" && c[3] > 0) arr[c[1]] = c[3] }
  close(f) }
function load_H(r,   f, line, c, H) { f = a "/profile_summary.tsv"
  while ((getline line < f) > 0) { split(line, c, "\t"); if (c[1] == r) H = c[5] } close(f); return H }
function load_a1(r, arr,   f, line, c) { f = a "/msd_fits.tsv"
  while ((getline line < f) > 0) { split(line, c, "\t"); if (c[1] == r && c[7] != "" && c[7] != "nan") arr[c[5]] = c[7] } close(f) }
function rms_dr(x, y, hmax,   h, s, k) { s = 0; k = 0
  for (h in x) if ((h in y) && h + 0 >= 5 && h + 0 <= hmax) { d = log(x[h] / y[h]) / log(10); s += d * d; k++ }
  return k ? sqrt(s / k) : "nan" }
function rms_a(x, y, hmax,   h, s, k) { s = 0; k = 0
  for (h in x) if ((h in y) && h + 0 >= 5 && h + 0 <= hmax) { d = x[h] - y[h]; s += d * d; k++ }
  return k ? sqrt(s / k) : "nan" }
BEGIN {
  n = split(runs, R, " ")
  for (i = 1; i <= n; i++) { have[R[i]] = 1; phi[R[i]] = load_phi(R[i]); H[R[i]] = load_H(R[i]) }
  print "observable\tamplitude\tsetting\tvalue\tdiff_to_ref\tscatter_packings\twithin"
  split("5.6e-4 2.5e-3", AMP, " ")
  for (q = 1; q <= 2; q++) {
    A = AMP[q]; ref = "ref_" A
    if (!(ref in have)) continue
    pk[1] = ref; np = 1
    if (("seed2_" A) in have) pk[++np] = "seed2_" A
    if (("seed3_" A) in have) pk[++np] = "seed3_" A
    hmax = H[ref] - 5; for (i = 1; i <= np; i++) if (H[pk[i]] - 5 < hmax) hmax = H[pk[i]] - 5
    # scatter between packings
    sp = 0; sd = 0; sa = 0; m = 0
    for (i = 1; i <= np; i++) for (j = i + 1; j <= np; j++) {
      delete X; delete Y; load_dr(pk[i], X); load_dr(pk[j], Y); sd += rms_dr(X, Y, hmax)
      delete X; delete Y; load_a1(pk[i], X); load_a1(pk[j], Y); sa += rms_a(X, Y, hmax)
      sp += (phi[pk[i]] > phi[pk[j]] ? phi[pk[i]] - phi[pk[j]] : phi[pk[j]] - phi[pk[i]]); m++ }
    scp = m ? sp / m : "nan"; scd = m ? sd / m : "nan"; sca = m ? sa / m : "nan"
    split("ref S75000 dt20 seed2 seed3", SET, " ")
    for (s = 1; s <= 5; s++) {
      r = SET[s] "_" A; if (!(r in have)) continue
      dp = phi[r] - phi[ref]; if (dp < 0) dp = -dp
      delete X; delete Y; load_dr(r, X); load_dr(ref, Y); dd = rms_dr(X, Y, hmax)
      delete X; delete Y; load_a1(r, X); load_a1(ref, Y); da = rms_a(X, Y, hmax)
      printf "dphi100\t%s\t%s\t%.4g\t%.3g\t%.3g\t%s\n", A, SET[s], phi[r], dp, scp, (m && dp <= scp) ? "yes" : (m ? "no" : "-")
      printf "dr_profile\t%s\t%s\t-\t%.3g\t%.3g\t%s\n", A, SET[s], dd, scd, (m && dd <= scd) ? "yes" : (m ? "no" : "-")
      printf "alpha1_profile\t%s\t%s\t-\t%.3g\t%.3g\t%s\n", A, SET[s], da, sca, (m && da <= sca) ? "yes" : (m ? "no" : "-")
    }
  }
}' > "$out/accuracy.tsv"

# the markdown table, with the cost per cycle
{
  echo "| ΔT | setting | steps/cycle | Δφ(100) | \|Δφ − ref\| | packing scatter | δr(h): RMS log10 factor to ref | scatter | α1(h): RMS diff to ref | scatter | measured rate [p-steps/s] |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|"
  for A in 5.6e-4 2.5e-3; do
    for S in ref S75000 dt20 seed2 seed3; do
      r="${S}_$A"
      [ -e "$out/series/$r.h5" ] || continue
      spc=25000; [ $S = S75000 ] && spc=75000; [ $S = dt20 ] && spc=10000
      awk -F'\t' -v A="$A" -v S="$S" -v spc="$spc" -v rate="$(rate "$r")" '
        $2 == A && $3 == S { v[$1] = $4; d[$1] = $5; s[$1] = $6; w[$1] = $7 }
        END { printf "| %s | %s | %s | %s | %s%s | %s | %s%s | %s | %s%s | %s | %s |\n", A, S, spc, v["dphi100"],
              d["dphi100"], w["dphi100"] == "no" ? " (out)" : "", s["dphi100"], d["dr_profile"], w["dr_profile"] == "no" ? " (out)" : "", s["dr_profile"],
              d["alpha1_profile"], w["alpha1_profile"] == "no" ? " (out)" : "", s["alpha1_profile"], rate }' "$out/accuracy.tsv"
    done
  done
} > "$out/accuracy.md"
cat "$out/accuracy.md"
