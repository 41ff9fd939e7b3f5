#!/bin/sh
# packings.sh SOURCE WORK — study/paper-scale/targeted/packings.sh on hand-made
# equal-dT.sh summaries: the median, and the mean, standard deviation and standard error
# of log10 Δφ over a set's packings, a failed run's row left out and counted, no log statistics for a set
# with a Δφ ≤ 0, the distance of two sets in decades with its standard error, and errors
# that name the file or the set.
. "$(dirname "$0")/lib.sh"
src=$1 work=$2
t="$src/study/paper-scale/targeted/packings.sh"
dl_workdir "$work"
mkdir a b z || fail "cannot make the set folders in $work"
hdr='family|kn|kt|mu|dTc|dT|dT_over_dTc|source|steps_per_cycle|dphi_5|dphi_10|dphi_end|cycles|ke_phase0_second_half'
row() { printf '%s|1e4|3.3e4|0.5|0.0007637|%s|3|/x|25000|0|0|%s|100|1e-6\n' "$1" "$2" "$3"; }
{ echo "$hdr"; row s1 2.291e-3 0.001; row s2 2.291e-3 1e-5; row s3 2.291e-3 0.0001
  echo 's4|1e4|3.3e4|0.5|0.0007637|2.291e-3|3|run failed: dilato: overlap limit'; } | tr '|' '\t' > a/summary.tsv
{ echo "$hdr"; row s1 5.6e-4 0.0001; row s2 5.6e-4 0.0001; } | tr '|' '\t' > b/summary.tsv
{ echo "$hdr"; row s1 0 4e-9; row s2 0 -1e-9; } | tr '|' '\t' > z/summary.tsv
PAIRS="a:b a:z" sh "$t" a b z > out.tsv 2> err.txt || fail "packings.sh failed: $(cat err.txt)"
# has LINE WHAT: out.tsv holds the tab-separated LINE ('|' for the tabs)
has() { grep -qxF "$(printf '%s' "$1" | tr '|' '\t')" out.tsv || fail "$2: $(grep "^${1%%|*}" out.tsv)"; }
# a: log10 = -3, -5, -4: mean -4, sd 1, se 1/√3; its failed row counted
has 'a|1e4/3.3e4/0.5|2.291e-3|3|100|3|1|0.001,1e-5,0.0001|0.0001|-4.000|1.000|0.577' "set a"
has 'b|1e4/3.3e4/0.5|5.6e-4|3|100|2|0|0.0001,0.0001|0.0001|-4.000|0.000|0.000' "set b"
has 'z|1e4/3.3e4/0.5|0|3|100|2|0|4e-9,-1e-9|1.5e-09|nan|nan|nan' "set z (a Δφ ≤ 0)"
has 'a-b|+0.00|0.58' "pair a:b"
has 'a-z|nan|nan' "pair a:z"
if PAIRS="a:q" sh "$t" a b > /dev/null 2> err.txt; then fail "a pair with an unknown set accepted"; fi
grep -q "PAIRS: q: no such set" err.txt || fail "unknown set: $(cat err.txt)"
if sh "$t" a nowhere > /dev/null 2> err.txt; then fail "a missing set accepted"; fi
grep -q "nowhere/summary.tsv: no such file" err.txt || fail "missing set: $(cat err.txt)"
cut -f1-11,13,14 b/summary.tsv > s && mv s b/summary.tsv   # drop dphi_end
if sh "$t" b > /dev/null 2> err.txt; then fail "a summary without dphi_end accepted"; fi
grep -q "b/summary.tsv: not an equal-dT.sh summary" err.txt || fail "no dphi_end: $(cat err.txt)"
echo "packings: all passed"
