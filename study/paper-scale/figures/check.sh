#!/bin/sh
# check.sh — sanity checks on the output of run.sh (the ctest test figures_quick runs
# `run.sh --quick` then this). Asserts only what is robust at quick scale (docs/figures.md):
#   1. every PNG (fig1…fig5) and every analysis TSV the figures use exists and is non-empty;
#   2. above dT_c (dT = 2.5e-3 and 5e-3) phi increases with cycles: dphi > 0 and the mean
#      phi over the last third of the frames exceeds that over the first third;
#   3. sigma_yy (dT = 2.5e-3) grows with depth and saturates: the bottom band is more
#      compressed than the middle band, the middle more than the top band, and the
#      increase over the lower half is smaller than over the upper half (Janssen);
#   4. MSD at dT = 5e-3: the median D of the top quarter > 3 x that of the bottom quarter.
#      With --strict (full scale) also: the median alpha1 of the top quarter > that of the
#      bottom quarter. At quick scale (40 cycles, ~8 grains per slice, a column still
#      compacting fast) alpha1 is ~1-1.5 everywhere and its top/bottom order flips from
#      one packing to the next, so there it is only printed.
#   usage: check.sh [--strict] OUT
strict=0
if [ "$1" = "--strict" ]; then strict=1; shift; fi
out=${1:?usage: check.sh [--strict] OUT}
a="$out/analysis"
fail=0
ok() { echo "check: ok   $*"; }
bad() { echo "check: FAIL $*"; fail=1; }
for k in 1 2 3 4 5; do
  f="$out/png/fig$k.png"
  if [ -s "$f" ] && [ "$(head -c 4 "$f" | od -An -c | tr -d ' ')" = "211PNG" ]; then ok "$f"; else bad "$f missing or not a PNG"; fi
done
for t in compaction_summary compaction_dT2.5e-3 compaction_dT5e-3 profile_summary profile_dr_dT2.5e-3 \
         profile_sigma_dT2.5e-3 msd_fits msd_dT5e-3 pdf_dT5e-3 pdf_summary trajectory_dT5e-3 \
         hotspots_dT5.6e-4 hot_dT5.6e-4 hotspots_dT1.87e-4 hotspots_dT1.87e-5; do
  f="$a/$t.tsv"
  if [ -s "$f" ] && [ "$(wc -l < "$f")" -ge 2 ]; then ok "$f"; else bad "$f missing or empty"; fi
done
[ $fail = 0 ] || { echo "check: files missing"; exit 1; }

# 2. compaction above dT_c
for r in dT2.5e-3 dT5e-3; do
  res=$(awk -F'\t' -v r="$r" 'NR > 1 && $1 == r { print $10 }' "$a/compaction_summary.tsv")
  thirds=$(awk -F'\t' 'NR > 1 { phi[n++] = $3 } END { k = int(n / 3); for (i = 0; i < k; i++) { lo += phi[i]; hi += phi[n - 1 - i] }
                                printf "%.8f %.8f", lo / k, hi / k }' "$a/compaction_$r.tsv")
  if awk -v d="$res" -v t="$thirds" 'BEGIN { split(t, p, " "); exit !(d > 0 && p[2] > p[1]) }'; then
    ok "$r: dphi = $res > 0; mean phi first/last third = $thirds"
  else bad "$r: phi does not increase (dphi = $res; first/last third $thirds)"; fi
done

# 3. sigma_yy grows with depth and saturates (bands of 10 % of H around 0.1, 0.5, 0.9 H)
H=$(awk -F'\t' 'NR > 1 && $1 == "dT2.5e-3" { print $5 }' "$a/profile_summary.tsv")
sig=$(awk -F'\t' -v H="$H" 'NR > 1 { for (b = 0; b < 3; b++) { c = (0.1 + 0.4 * b) * H
        if ($1 >= c - 0.05 * H && $1 < c + 0.05 * H) { s[b] += $2; n[b]++ } } }
      END { printf "%.4g %.4g %.4g", s[0] / n[0], s[1] / n[1], s[2] / n[2] }' "$a/profile_sigma_dT2.5e-3.tsv")
if awk -v t="$sig" 'BEGIN { split(t, s, " "); exit !(s[1] > s[2] && s[2] > s[3] && s[3] >= 0 && (s[1] - s[2]) < (s[2] - s[3])) }'; then
  ok "sigma_yy at 0.1/0.5/0.9 H = $sig: grows with depth, saturates (lower-half increase < upper-half)"
else bad "sigma_yy at 0.1/0.5/0.9 H = $sig: not growing-and-saturating"; fi

# 4. MSD: top more mobile than bottom (medians over the slices of each quarter)
H5=$(awk -F'\t' 'NR > 1 && $1 == "dT5e-3" { print $5 }' "$a/profile_summary.tsv")
msd=$(awk -F'\t' -v H="$H5" 'NR > 1 && $1 == "dT5e-3" && $7 != "nan" {
        if ($5 < 0.25 * H) { ab[nb] = $7; db[nb] = $11; nb++ } else if ($5 > 0.75 * H && $5 < H) { at[nt] = $7; dt[nt] = $11; nt++ } }
      function med(x, n,   i, j, t) { for (i = 1; i < n; i++) for (j = i; j > 0 && x[j - 1] > x[j]; j--) { t = x[j]; x[j] = x[j - 1]; x[j - 1] = t }
                                     return n % 2 ? x[int(n / 2)] : (x[n / 2 - 1] + x[n / 2]) / 2 }
      END { printf "%.4g %.4g %.4g %.4g", med(db, nb), med(dt, nt), med(ab, nb), med(at, nt) }' "$a/msd_fits.tsv")
if awk -v t="$msd" 'BEGIN { split(t, m, " "); exit !(m[2] > 3 * m[1]) }'; then
  ok "median D bottom/top quarter = $(echo "$msd" | cut -d' ' -f1,2) d^2/cycle: top > 3 x bottom"
else bad "median D bottom/top quarter = $(echo "$msd" | cut -d' ' -f1,2) d^2/cycle: top not > 3 x bottom"; fi
if awk -v t="$msd" 'BEGIN { split(t, m, " "); exit !(m[4] > m[3]) }'; then
  ok "median alpha1 bottom/top quarter = $(echo "$msd" | cut -d' ' -f3,4): top > bottom"
elif [ $strict = 1 ]; then bad "median alpha1 bottom/top quarter = $(echo "$msd" | cut -d' ' -f3,4): top not > bottom"
else echo "check: note median alpha1 bottom/top quarter = $(echo "$msd" | cut -d' ' -f3,4) (not asserted at quick scale)"; fi
[ $fail = 0 ] && echo "check: all passed" || echo "check: FAILED"
exit $fail
