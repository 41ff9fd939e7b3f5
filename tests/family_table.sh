#!/bin/sh
# family_table.sh SOURCE WORK — study/paper-scale/family-table.sh on a hand-made
# compaction_summary.tsv and compaction_spread.tsv: rows sorted by family then ΔT, the
# reference family's Δφ at equal ΔT/ΔT_c and at equal ΔT beside the other families' runs
# (— where the spread table has none), "≤ 2σ" where Δφ is not above twice its noise, the
# columns found by name (an extra column in front moves nothing), and errors that name
# the file and the missing column or family.
. "$(dirname "$0")/lib.sh"
src=$1 work=$2
t="$src/study/paper-scale/family-table.sh"
dl_workdir "$work"
tab() { printf '%s' "$1" | tr '|' '\t'; }
tab 'extra|run|amplitude|kn|kt|mu|dTc|dT_over_dTc|phi0|n_cycles|dphi|family|dphi_err
x|soft-b|0.003|100000|100|0.5|0.004|0.75|0.85|1000|0.0002|1|0.00005
x|ref-hi|0.002|100000|33000|0.3|0.0002|10|0.81|1000|0.003|0|0.0004
x|soft-a|0.0004|100000|100|0.5|0.004|0.1|0.85|1000|0.00001|1|0.00004
x|ref-lo|0.0001|100000|33000|0.3|0.0002|0.5|0.81|1000|-0.00000001|0|0.00000002
' > compaction_summary.tsv
tab 'run|family|other_family|other_dphi_at_x|log10_ratio|other_dphi_at_dT|log10_ratio_at_dT
soft-b|1|0|nan|nan|0.002|-1
ref-hi|0|1|nan|nan|0.0002|1
' > compaction_spread.tsv
sh "$t" . > out.md 2> err.txt || fail "family-table.sh failed: $(cat err.txt)"
[ "$(wc -l < out.md)" = 6 ] || fail "not a header, a rule and 4 rows: $(cat out.md)"
[ "$(sed -n '3,6p' out.md | cut -d'|' -f3 | tr -d ' ' | tr '\n' ' ')" = "ref-lo ref-hi soft-a soft-b " ] ||
  fail "rows not by family, then ΔT: $(cat out.md)"
grep -q '^| family (k_n, k_t, μ) .* (1e5, 3.3e4, 0.3) at equal ΔT/ΔT_c | (1e5, 3.3e4, 0.3) at equal ΔT |$' out.md ||
  fail "header: $(head -1 out.md)"
grep -qF '| 1e5, 100, 0.5 | soft-b | 3e-3 | 0.75 | 0.8500 | 1000 | 2.0e-4 ± 5.0e-5 | — | 2.0e-3 (-1.00 dec) |' out.md ||
  fail "soft-b row: $(grep soft-b out.md)"
grep -qF '| soft-a | 4e-4 | 0.1 | 0.8500 | 1000 | 1.0e-5 ± 4.0e-5 (≤ 2σ) | — | — |' out.md ||
  fail "soft-a row (no spread row, within noise): $(grep soft-a out.md)"
grep -qF '| 1e5, 3.3e4, 0.3 | ref-lo | 1e-4 | 0.5 | 0.8100 | 1000 | -1.0e-8 ± 2.0e-8 (≤ 2σ) | | |' out.md ||
  fail "reference row: $(grep ref-lo out.md)"
# another reference family: its own runs get no comparison, the others the spread rows against it
REF=1 sh "$t" . > out1.md 2> err.txt || fail "REF=1 failed: $(cat err.txt)"
grep -qF '| ref-hi | 2e-3 | 10 | 0.8100 | 1000 | 3.0e-3 ± 4.0e-4 | — | 2.0e-4 (+1.00 dec) |' out1.md ||
  fail "REF=1: $(grep ref-hi out1.md)"
if REF=7 sh "$t" . > /dev/null 2> err.txt; then fail "REF=7 accepted"; fi
grep -q "compaction_summary.tsv: no family 7" err.txt || fail "REF=7: $(cat err.txt)"
cut -f1-10,12,13 compaction_summary.tsv > s && mv s compaction_summary.tsv   # drop dphi
if sh "$t" . > /dev/null 2> err.txt; then fail "a summary without dphi accepted"; fi
grep -q "compaction_summary.tsv: no column dphi" err.txt || fail "missing column: $(cat err.txt)"
rm compaction_spread.tsv
if sh "$t" . > /dev/null 2> err.txt; then fail "a missing spread table accepted"; fi
grep -q "cannot read ./compaction_spread.tsv" err.txt || fail "missing file: $(cat err.txt)"
echo "family_table: all passed"
