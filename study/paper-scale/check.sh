#!/bin/sh
# check.sh CAMPAIGN_DIR BUILD_DIR — compare regenerated points with the committed tables:
# every finished point of DIR/runs/default (1000 cycles) and DIR/runs/default-100 (check.plan:
# the first 100 cycles of default.sweep p000 and p008) against
# results/paper-scale/compaction_dT*.tsv, cycle by cycle, at the committed table's precision
# (10 significant digits in the first campaign's tables, 17 in the later ones). Prints one
# line per point; exit 1 when a point differs.
set -u
dir=${1:?usage: check.sh CAMPAIGN_DIR BUILD_DIR}; build=${2:?}
R=$(cd "$(dirname "$0")" && pwd)/results/paper-scale
tmp=$(mktemp -d) && trap 'rm -rf "$tmp"' EXIT
bad=0
for sw in default default-100; do
  [ -f "$dir/runs/$sw/index.tsv" ] || continue
  while IFS='	' read -r p folder amp rest; do
    [ "$p" = point ] && continue
    s="$dir/runs/$sw/$folder/series.h5"
    st="$dir/runs/$sw/$folder/status.txt"
    grep -q '^stage = done' "$st" 2>/dev/null || continue
    # the run names of the campaign: dT5e-3, dT1.87e-5 (mantissa without trailing zeros)
    ref="$R/compaction_dT$(awk -v a="$amp" 'BEGIN { s = sprintf("%.6e", a); split(s, q, "e"); m = q[1]
      sub(/0+$/, "", m); sub(/\.$/, "", m); printf "%se%d", m, q[2] + 0 }').tsv"
    [ -f "$ref" ] || { echo "$sw/$p: no committed table $ref"; continue; }
    "$build/dilato-compaction" --no-plot --out "$tmp/$sw-$p" "$s" > /dev/null 2>&1 || { echo "$sw/$p: dilato-compaction failed"; bad=1; continue; }
    t="$tmp/$sw-$p/compaction_$p.tsv"
    n=$(($(wc -l < "$t") - 1))
    # digits of the committed table: those of its second row's phi
    dg=$(awk -F'\t' 'NR == 3 { x = $3; sub(/^0\./, "", x); print length(x) }' "$ref")
    paste "$ref" "$t" | awk -F'\t' -v n="$n" -v dg="$dg" -v name="$sw/$p (dT = $amp)" '
      NR == 1 || NR > n + 1 { next }
      { fmtd = (dg >= 16) ? $7 : sprintf("%.10g", $7); if (fmtd != $3 || $1 != $5) bad++ }
      END { dd = (dg >= 16) ? "17" : "10"; res = bad ? bad " differ" : "identical"
            printf "%s: cycles 0-%d against the committed table (%s digits): %s\n", name, n - 1, dd, res
            exit (bad ? 1 : 0) }' || bad=1
  done < "$dir/runs/$sw/index.tsv"
done
exit $bad
