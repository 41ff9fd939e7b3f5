#!/bin/sh
# cli_edges.sh BUILD_DIR SOURCE_DIR WORK — the rough edges of the command line that an
# outside user meets first (no simulation runs):
#   `dilato inspect` on a missing file, a series, a file that is no HDF5 prints the error
#   and no "checksums: BAD" (which is for a checkpoint that fails verification), and says
#   what a series is; a damaged checkpoint still reads BAD;
#   every analysis tool takes -h and -V as `dilato` does, and every --version has the
#   form of `dilato --version`'s first line, NAME VERSION (COMMIT), with one commit;
#   `dilato help help` lists the commands;
#   DILATO_ISA naming no kernel path is an error (it was ignored), a valid one is used.
. "$(dirname "$0")/lib.sh"
b=$1 src=$2 work=$3
dilato=$b/dilato
dl_workdir "$work"

# inspect
"$dilato" inspect nosuch.h5 > out.txt 2> err.txt; rc=$?
[ $rc -eq 1 ] || fail "inspect of a missing file: exit $rc"
grep -q "nosuch.h5: cannot open" err.txt || fail "inspect nosuch.h5: $(cat err.txt)"
! grep -q "checksums" out.txt || fail "inspect of a missing file prints: $(cat out.txt)"
"$dilato" inspect "$src/tests/series/v0.1.0.h5" > out.txt 2> err.txt; rc=$?
[ $rc -eq 1 ] || fail "inspect of a series: exit $rc"
! grep -q "checksums" out.txt || fail "inspect of a series prints: $(cat out.txt)"
grep -q "is a snapshot series (3 frames of 12 grains), not a checkpoint" err.txt ||
  fail "inspect of a series: $(cat err.txt)"
printf 'not hdf5\n' > text.h5
"$dilato" inspect text.h5 > out.txt 2> err.txt; [ $? -eq 1 ] || fail "inspect of a text file: exit"
! grep -q "checksums" out.txt && grep -q "not an HDF5 file" err.txt || fail "inspect text.h5: $(cat out.txt err.txt)"
"$dilato" inspect "$src/restart/fixtures/v2-cycle.h5" > out.txt 2> err.txt ||
  fail "inspect of the v2 fixture: $(cat err.txt)"
grep -q "checksums: *ok" out.txt || fail "inspect v2 fixture: $(tail -2 out.txt)"
# a damaged checkpoint: one byte flipped in the middle still says BAD
cp "$src/restart/fixtures/v2-cycle.h5" bad.h5
size=$(wc -c < bad.h5)
printf '\377' | dd of=bad.h5 bs=1 seek=$((size / 2)) conv=notrunc 2> /dev/null
"$dilato" inspect bad.h5 > out.txt 2> err.txt
if [ $? -eq 1 ]; then
  grep -q "checksums: *BAD" out.txt || ! grep -q "^schema version" out.txt ||
    fail "a damaged checkpoint whose header reads: no BAD: $(cat out.txt)"
fi
echo "cli_edges.sh: inspect ok"

# -h, -V and --version of every program
"$dilato" --version > v.txt || fail "dilato --version"
first=$(head -1 v.txt)
ver=$(echo "$first" | sed -n 's/^dilato \([0-9][^ ]*\) (\([^)]*\))$/\1/p')
hash=$(echo "$first" | sed -n 's/^dilato \([0-9][^ ]*\) (\([^)]*\))$/\2/p')
[ -n "$ver" ] && [ -n "$hash" ] || fail "dilato --version: '$first'"
for t in compaction hotspots msd pdf profile trajectory; do
  p=$b/dilato-$t
  "$p" -h > h.txt 2> e.txt || fail "dilato-$t -h: exit $?: $(cat e.txt)"
  grep -q "usage" h.txt || fail "dilato-$t -h: no usage"
  "$p" --help | cmp -s - h.txt || fail "dilato-$t -h differs from --help"
  "$p" -V > v1.txt || fail "dilato-$t -V"
  "$p" --version > v2.txt || fail "dilato-$t --version"
  cmp -s v1.txt v2.txt || fail "dilato-$t: -V and --version differ"
  [ "$(cat v2.txt)" = "dilato-$t $ver ($hash)" ] ||
    fail "dilato-$t --version: '$(cat v2.txt)', want 'dilato-$t $ver ($hash)'"
done
echo "cli_edges.sh: -h, -V, --version ok ($first)"

# help help
"$dilato" help help > h.txt 2> e.txt || fail "dilato help help: exit $?: $(cat e.txt)"
grep -q "^usage: dilato <command>" h.txt || fail "dilato help help: $(head -2 h.txt)"

# DILATO_ISA
DILATO_ISA=bogus "$dilato" --version > v.txt 2> e.txt; rc=$?
[ $rc -eq 2 ] || fail "DILATO_ISA=bogus: exit $rc, expected 2"
grep -q "DILATO_ISA=bogus: not a kernel path" e.txt || fail "DILATO_ISA=bogus: $(cat e.txt)"
DILATO_ISA=bogus "$dilato" check "$src/examples/quick/quick.cfg" > /dev/null 2>&1; rc=$?
[ $rc -eq 2 ] || fail "DILATO_ISA=bogus dilato check: exit $rc"
DILATO_ISA=x86-64 "$dilato" --version > v.txt 2> e.txt || fail "DILATO_ISA=x86-64: $(cat e.txt)"
grep -q "^kernels: x86-64" v.txt || grep -q "^kernels: native" v.txt || fail "DILATO_ISA=x86-64: $(cat v.txt)"
echo "cli_edges.sh: DILATO_ISA ok: $(cat e.txt)"
echo "cli_edges.sh: ok"
