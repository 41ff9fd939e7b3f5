#!/bin/sh
# isa_path.sh ISA DILATO TEST_RESTART TEST_DETERMINISM — the hot kernels' path ISA
# (x86-64, avx2, avx512; src/isa.h), forced with DILATO_ISA, gives the golden fixtures'
# stored hashes (test_restart fixture, and fixture_v5 for the kernels of the slip rule
# "never" and the k_t scaling "reff") and the same bits at 1, 2, 3 and 4 threads
# (test_determinism). Exit 77 (skipped) when this CPU lacks ISA or the build has one path.
. "$(dirname "$0")/lib.sh"
isa=$1 dilato=$2 restart=$3 determinism=$4
DILATO_ISA=$isa; export DILATO_ISA
got=$("$dilato" --version | sed -n 's/^kernels: //p')
[ "$got" = "$isa" ] || dl_skip "asked for $isa, this CPU/build runs $got"
best=$(env -u DILATO_ISA "$dilato" --version | sed -n 's/^kernels: //p')
echo "isa_path.sh: kernels $isa (default here: $best)"
"$restart" fixture || fail "test_restart fixture with the $isa kernels"
if [ "$isa" = "$best" ]; then
  echo "isa_path.sh: $isa is the default path: test_determinism runs it"
else
  "$determinism" || fail "test_determinism with the $isa kernels"
fi
"$restart" fixture_v5 || exit 1
echo "isa_path.sh: $isa: golden hash and determinism ok"
