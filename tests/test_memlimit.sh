#!/bin/sh
# test_memlimit.sh — runs under an address-space limit (ulimit -v). A run the limit cannot
# hold is refused before anything is read or written, with the amount it needs; a resume
# whose checks of its checkpoints would not get the memory they need stops with "out of
# memory ... no checkpoint was skipped" and leaves the folder as it was — it never takes a
# good checkpoint for a damaged one (which would resume from an older one, or start over).
# Then, without the limit, the same command resumes from the newest checkpoint to the
# straight run's final state. Not under AddressSanitizer (it reserves terabytes of address
# space up front): labelled slow, which the sanitizer pass leaves out.
# Usage: test_memlimit.sh DILATO
set -u
. "$(dirname "$0")/lib.sh"
BIN=${1:?usage: test_memlimit.sh DILATO}
dl_tmpdir; T=$dl_tmp
cd "$T" || fail "cannot enter $T"
cat > s.cfg <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
grains = { count = 150; seed = 5; };
container = { width = 8.0; };
deposition = { drag = 3.0; settle_ke = 1e-3; relax_steps = 300; batch = 40; };
cycling = { amplitude = 5e-3; steps_per_cycle = 400; cycles = 4; };
output = { snapshot_every = 1; checkpoint_every = 1; checkpoint_keep = 10; report_seconds = 100; };
CFG
# 1. a limit below what the run needs: refused up front, nothing created
(ulimit -v 60000 && exec "$BIN" run s.cfg --out A --threads 2 --quiet) > out 2>&1; rc=$?
[ $rc -eq 1 ] || { cat out >&2; fail "run under 60000 KiB: exit $rc, expected 1"; }
grep -q "the run needs about [0-9]* MiB of address space (150 grains, 2 threads.*but the limit is 59 MiB (ulimit -v 60000)" out ||
  { cat out >&2; fail "no message with the amount needed"; }
[ ! -e A ] || fail "the refused run created its folder"
echo "refused up front: $(grep -o 'the run needs about [0-9]* MiB' out)"
# the amount grows with the grains: a million-grain scene under 200 MiB
sed 's/count = 150;/count = 1000000;/; s/width = 8.0;/width = 1000.0;/' s.cfg > big.cfg
(ulimit -v 204800 && exec "$BIN" run big.cfg --out B --threads 1 --quiet) > out 2>&1; rc=$?
[ $rc -eq 1 ] && grep -q "(1000000 grains, 1 thread:" out || { cat out >&2; fail "the million-grain scene: exit $rc"; }
need=$(grep -o 'the run needs about [0-9]* MiB' out | grep -o '[0-9]*')
[ "$need" -gt 600 ] || fail "a million grains said to need only $need MiB"
echo "a million grains: about $need MiB"
# 2. a folder with checkpoints at cycles 1..3; the resume's checks starved of memory
"$BIN" run s.cfg --out A --threads 1 --quiet --until-cycle 3 || fail "run to cycle 3 exited $?"
state() { (cd A && find . -type f | LC_ALL=C sort | while read -r f; do
  printf '%s %s %s\n' "$f" "$(stat -c '%s %Y' "$f")" "$(sha256sum < "$f" | cut -c1-16)"; done); }
state > before
lim=0
for v in 70000 76000 80000 86000; do # the first limit the up-front check lets through
  (ulimit -v $v && DILATO_MEMORY_CHECK=0 exec "$BIN" run s.cfg --out A --threads 1 --quiet) > out 2>&1; rc=$?
  if grep -q "no checkpoint was skipped" out; then lim=$v; break; fi
  [ $rc -eq 0 ] && fail "resume under $v KiB finished: no limit of this list starves the checks"
done
[ $lim -gt 0 ] || { cat out >&2; fail "no limit gave the 'out of memory ... no checkpoint was skipped' refusal"; }
[ $rc -eq 1 ] || { cat out >&2; fail "resume under $lim KiB: exit $rc, expected 1"; }
grep -q "skipped bad checkpoint\|damaged" out && { cat out >&2; fail "a checkpoint was called damaged for lack of memory"; }
state > after
diff before after >&2 || fail "the refused resume changed the folder"
echo "starved checks under $lim KiB: $(grep -o 'out of memory (the memory limit[^)]*' out | cut -c1-120)…; folder untouched"
# 3. without the limit: resumes from the newest checkpoint, to the straight run's state
"$BIN" run s.cfg --out A --threads 1 > out 2>&1 || { cat out >&2; fail "resume without the limit exited $?"; }
grep -q "resuming from A/restart/$(ls A/restart | grep '^ckpt-' | sed -n 3p)" out ||
  { cat out >&2; ls A/restart >&2; fail "did not resume from the newest checkpoint of cycle 3"; }
"$BIN" run s.cfg --out S --threads 1 --quiet || fail "straight run exited $?"
"$BIN" diff "$(ls A/restart/ckpt-*.h5 | tail -n 1)" "$(ls S/restart/ckpt-*.h5 | tail -n 1)" > d ||
  { cat d >&2; fail "the resumed run's final state differs from the straight run's"; }
echo "resumed without the limit from the newest checkpoint: final state identical; ok"
