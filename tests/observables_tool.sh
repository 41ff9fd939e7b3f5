#!/bin/sh
# observables_tool.sh TOOL SERIES OUTDIR — dilato-observables on a stored series (the
# 0.1.0 fixture): one row per frame with the series' scalars, a window summary whose
# median and mean of phi are those of the table's own rows (recomputed here with awk),
# and the refusals (an empty window, --to before --from, a missing file) with their exit
# codes.
set -u
. "$(dirname "$0")/lib.sh"
tool=$1 series=$2 out=$3
dl_workdir "$out"
"$tool" --out "$out" --from 2 --to 3 "$series" 2>"$out/err" || fail "exit $? ($(cat "$out/err"))"
t="$out/observables_v0.1.0.tsv"
[ -f "$t" ] || fail "no table $t"
head -1 "$t" | grep -q "^frame	step	time	cycle	phase	phi	ke	coordination	height" || fail "header: $(head -1 "$t")"
frames=$(awk 'NR > 1' "$t" | wc -l)
[ "$frames" -eq 3 ] || fail "$frames rows, the fixture has 3 frames"
# the window's phi from the table itself: median and mean over rows whose cycle is in [2, 3]
want=$(awk -F'\t' 'NR > 1 && $4 >= 2 && $4 <= 3 { v[n++] = $6; s += $6 }
  END { for (i = 0; i < n; i++) for (j = i + 1; j < n; j++) if (v[j] < v[i]) { t = v[i]; v[i] = v[j]; v[j] = t }
        m = n % 2 ? v[int(n / 2)] : (v[n / 2 - 1] + v[n / 2]) / 2; printf "%d %.8g %.8g", n, m, s / n }' "$t")
got=$(awk -F'\t' 'NR == 2 { printf "%d %.8g %.8g", $4, $5, $6 }' "$out/observables_summary.tsv")
[ "$want" = "$got" ] || fail "summary '$got', from the table '$want'"
echo "observables_tool.sh: $frames frames; window 2..3: frames, median, mean of phi = $got"
"$tool" --out "$out" --from 900 "$series" 2>"$out/err"; rc=$?
[ $rc -eq 1 ] && grep -q "no frame with a cycle in \[900," "$out/err" || fail "empty window: exit $rc, $(cat "$out/err")"
"$tool" --out "$out" --from 5 --to 2 "$series" 2>"$out/err"; rc=$?
[ $rc -eq 2 ] && grep -q "before --from" "$out/err" || fail "--to < --from: exit $rc"
"$tool" --out "$out" "$out/nonexistent.h5" 2>"$out/err"; rc=$?
[ $rc -ne 0 ] && grep -q "nonexistent.h5" "$out/err" || fail "missing file: exit $rc, $(cat "$out/err")"
echo "observables_tool.sh: ok"
