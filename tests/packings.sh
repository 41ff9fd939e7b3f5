#!/bin/sh
# packings.sh SOURCE WORK — examples/paper-campaign/targeted/packings.sh on hand-made
# equal-dT.sh summaries: the mean, standard deviation and standard error of log10 Δφ over
# a set's packings, a failed run's row left out and counted, no log statistics for a set
# with a Δφ ≤ 0, the distance of two sets in decades with its standard error, and errors
# that name the file or the set.
src=$1 work=$2
t="$src/examples/paper-campaign/targeted/packings.sh"
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$work" && mkdir -p "$work/a" "$work/b" "$work/z" && cd "$work" || exit 1
hdr='family|kn|kt|mu|dTc|dT|dT_over_dTc|source|steps_per_cycle|dphi_5|dphi_10|dphi_end|cycles|ke_phase0_second_half'
row() { printf '%s|1e4|3.3e4|0.5|0.0007637|%s|3|/x|25000|0|0|%s|100|1e-6\n' "$1" "$2" "$3"; }
{ echo "$hdr"; row s1 2.291e-3 0.001; row s2 2.291e-3 1e-5; row s3 2.291e-3 0.0001
  echo 's4|1e4|3.3e4|0.5|0.0007637|2.291e-3|3|run failed: dilato: overlap limit'; } | tr '|' '\t' > a/summary.tsv
{ echo "$hdr"; row s1 5.6e-4 0.0001; row s2 5.6e-4 0.0001; } | tr '|' '\t' > b/summary.tsv
{ echo "$hdr"; row s1 0 4e-9; row s2 0 -1e-9; } | tr '|' '\t' > z/summary.tsv
PAIRS="a:b a:z" sh "$t" a b z > out.tsv 2> err.txt || fail "packings.sh failed: $(cat err.txt)"
# a: log10 = -3, -5, -4: mean -4, sd 1, se 1/√3
grep -qF "$(printf 'a\t1e4/3.3e4/0.5\t2.291e-3\t3\t100\t3\t1\t0.001,1e-5,0.0001\t0.0001\t-4.000\t1.000\t0.577')" out.tsv ||
  fail "set a: $(grep '^a' out.tsv)"
grep -qF "$(printf 'b\t1e4/3.3e4/0.5\t5.6e-4\t3\t100\t2\t0\t0.0001,0.0001\t0.0001\t-4.000\t0.000\t0.000')" out.tsv ||
  fail "set b: $(grep '^b' out.tsv)"
grep -qF "$(printf 'z\t1e4/3.3e4/0.5\t0\t3\t100\t2\t0\t4e-9,-1e-9\t1.5e-09\tnan\tnan\tnan')" out.tsv ||
  fail "set z (a Δφ ≤ 0): $(grep '^z' out.tsv)"
grep -qF "$(printf 'a-b\t+0.00\t0.58')" out.tsv || fail "pair a:b: $(grep '^a-b' out.tsv)"
grep -qF "$(printf 'a-z\tnan\tnan')" out.tsv || fail "pair a:z: $(grep '^a-z' out.tsv)"
if PAIRS="a:q" sh "$t" a b > /dev/null 2> err.txt; then fail "a pair with an unknown set accepted"; fi
grep -q "PAIRS: q: no such set" err.txt || fail "unknown set: $(cat err.txt)"
if sh "$t" a nowhere > /dev/null 2> err.txt; then fail "a missing set accepted"; fi
grep -q "nowhere/summary.tsv: no such file" err.txt || fail "missing set: $(cat err.txt)"
cut -f1-11,13,14 b/summary.tsv > s && mv s b/summary.tsv   # drop dphi_end
if sh "$t" b > /dev/null 2> err.txt; then fail "a summary without dphi_end accepted"; fi
grep -q "b/summary.tsv: not an equal-dT.sh summary" err.txt || fail "no dphi_end: $(cat err.txt)"
echo "packings: all passed"
