#!/bin/sh
# targeted_slices.sh SOURCE WORK TOOLS MAKE_SERIES — study/paper-scale/targeted/slices.sh
# (dilato-profile --between) on a series written with the public writer: 40 grains on a
# vertical line, those above 20 d lowered by 0.5 d between cycles 1 and 2 (a frame at
# phase 0.5 between them is not a cycle's frame): per 10 d slice the grain count, the
# grains moved over 0.1 d and the median displacements; a cycle the series lacks and a
# file that is not a series are named.
. "$(dirname "$0")/lib.sh"
src=$1 work=$2 tools=$3 make=$4
t="$src/study/paper-scale/targeted/slices.sh"
dl_workdir "$work"
"$make" series.h5 || fail "make_slices_series"
printf 'not an HDF5 file\n' > other.h5
export TOOLS="$tools"
sh "$t" series.h5 1 2 10 test > out.tsv 2> err.txt || fail "slices.sh failed: $(cat err.txt)"
grep -qx '# column height 40 -> 39.5 d, coordination 2 -> 2, phi 0.8 -> 0.81' out.tsv || fail "header: $(sed -n 2p out.tsv)"
[ "$(tail -n +4 out.tsv | tr '\t' ' ' | tr '\n' '|')" = "0 10 10 0 0 0|10 20 10 0 0 0|20 30 10 10 0.5 -0.5|30 40 10 10 0.5 -0.5|" ] ||
  fail "slices: $(tail -n +4 out.tsv)"
if sh "$t" series.h5 1 7 > /dev/null 2> err.txt; then fail "a missing cycle accepted"; fi
grep -q "series.h5: no frame at phase 0 of cycle 7 (cycles 0..2)" err.txt || fail "missing cycle: $(cat err.txt)"
if sh "$t" other.h5 0 1 > /dev/null 2> err.txt; then fail "a file without a series accepted"; fi
grep -q "other.h5" err.txt || fail "not a series: $(cat err.txt)"
if sh "$t" series.h5 2 1 > /dev/null 2> err.txt; then fail "CYCLE_A > CYCLE_B accepted"; fi
grep -q "need CYCLE_A < CYCLE_B" err.txt || fail "order: $(cat err.txt)"
echo "targeted_slices: all passed ($(grep -c . err.txt) line(s) for the last refusal: $(head -c 80 err.txt))"
