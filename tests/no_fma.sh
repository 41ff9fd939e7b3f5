#!/bin/sh
# no_fma.sh LIBRARY — fail if the compiled library contains a fused multiply-add.
# The bits of a run must not depend on the build (DESIGN-notes.md, "-march=native"):
# -ffp-contract=off forbids contraction, but gcc 12's vectoriser still formed
# vfmaddsub from an alternating (a - b·c, d + e·f) pair in a trial kernel (while writing commit 452adaf).
# This test catches any such instruction in whatever the compiler produced.
. "$(dirname "$0")/lib.sh"
lib=${1:?usage: no_fma.sh LIBRARY}
command -v objdump >/dev/null || fail "objdump not found (binutils)"
hits=$(objdump -d --no-show-raw-insn "$lib" | grep -E '\bv?f(n)?m(add|sub|addsub|subadd)[0-9]*[ps][sd]\b' | head -5)
[ -z "$hits" ] ||
  fail "$lib contains fused multiply-add instructions (results would differ from a portable build):
$hits"
echo "no_fma.sh: no fused multiply-add in $lib"
