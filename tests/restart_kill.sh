#!/bin/sh
# restart_kill.sh — process-level resume of `dilato run` (DESIGN.md §3 rule 5, §4).
# A straight run A; run B stopped by SIGTERM (exit 75, checkpoint written) and rerun;
# run C killed with kill -9 at pseudo-random moments (some in the middle of writing a
# checkpoint: they are written every 0.18 s of wall time) and rerun until done, alternating 1 and 2
# threads. The final checkpoints must be bit-identical (`dilato diff` exit 0) and the
# snapshot series identical (h5diff), and every surviving checkpoint must verify.
# Usage: restart_kill.sh PATH/TO/dilato
set -u
# 2-thread runs on a busy 2-core machine: let idle OpenMP threads sleep, not spin
export OMP_WAIT_POLICY=passive
BIN=${1:?usage: restart_kill.sh DILATO}
W=$(mktemp -d /tmp/dl_restart_kill_XXXXXX)
fail() { echo "FAIL: $*" >&2; echo "files kept in $W" >&2; exit 1; }
cat > "$W/scene.cfg" <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
grains = { count = 240; seed = 7; };
container = { width = 10.0; };
deposition = { drag = 3.0; spin_drag = 3.0; settle_ke = 1e-3; relax_steps = 300; batch = 60; };
cycling = { amplitude = 5e-3; steps_per_cycle = 400; cycles = 30; };
output = { snapshot_every = 1; checkpoint_every = 3; checkpoint_minutes = 0.003; checkpoint_keep = 2;
           report_seconds = 100; };
CFG

"$BIN" run --out "$W/A" --threads 1 --quiet "$W/scene.cfg" || fail "straight run exited $?"
finalA=$(ls "$W"/A/restart/ckpt-*.h5 | tail -n 1)
[ -n "$finalA" ] || fail "straight run left no checkpoint"

# B: SIGTERM while running, then the very same command again
"$BIN" run --out "$W/B" --threads 2 --quiet "$W/scene.cfg" &
pid=$!
sleep 0.7
kill -TERM $pid 2>/dev/null
wait $pid
rc=$?
[ $rc -eq 75 ] || [ $rc -eq 0 ] || fail "SIGTERM: exit $rc, expected 75"
[ $rc -eq 75 ] && echo "SIGTERM: exit 75 with a checkpoint"
"$BIN" inspect "$(ls "$W"/B/restart/ckpt-*.h5 | tail -n 1)" > /dev/null || fail "SIGTERM checkpoint does not verify"
"$BIN" run --out "$W/B" --threads 1 --quiet "$W/scene.cfg" || fail "rerun after SIGTERM exited $?"

# C: kill -9 at several moments (delays from a fixed list: the test is repeatable)
kills=0
for d in 0.35 0.9 0.13 0.6 0.27 1.1 0.05 0.45; do
  th=$((kills % 2 + 1))
  "$BIN" run --out "$W/C" --threads $th --quiet "$W/scene.cfg" 2>>"$W/C.log" &
  pid=$!
  sleep $d
  if kill -KILL $pid 2>/dev/null; then kills=$((kills + 1)); fi
  wait $pid 2>/dev/null
done
echo "kill -9: $kills kills"
"$BIN" run --out "$W/C" --threads 1 --quiet "$W/scene.cfg" 2>>"$W/C.log" || fail "final rerun of C exited $?"
grep -q "skipped bad checkpoint" "$W/C.log" && echo "(a damaged newest checkpoint was skipped on resume)"

for X in B C; do
  finalX=$(ls "$W"/$X/restart/ckpt-*.h5 | tail -n 1)
  [ "$(basename "$finalX")" = "$(basename "$finalA")" ] || fail "$X final $(basename "$finalX") != $(basename "$finalA")"
  "$BIN" diff "$finalA" "$finalX" > "$W/diff-$X.txt"
  rc=$?
  [ $rc -eq 0 ] || { cat "$W/diff-$X.txt" >&2; fail "$X: final state differs (dilato diff exit $rc)"; }
  for f in "$W"/$X/restart/ckpt-*.h5; do
    "$BIN" inspect "$f" > /dev/null 2>&1 || fail "$f does not verify"
  done
  if command -v h5diff > /dev/null 2>&1; then
    h5diff "$W/A/series.h5" "$W/$X/series.h5" > "$W/h5diff-$X.txt" 2>&1 || {
      head -20 "$W/h5diff-$X.txt" >&2; fail "$X: snapshot series differs"; }
  fi
done
# diff must say so when states differ
"$BIN" diff "$finalA" "$(ls "$W"/A/restart/ckpt-*.h5 | head -n 1)" > /dev/null
rc=$?
[ $rc -eq 4 ] || fail "dilato diff of different states exited $rc, expected 4"
"$BIN" inspect "$W/scene.cfg" > /dev/null 2>&1 && fail "inspect accepted a text file"
echo "ok: straight, SIGTERM-resumed and kill-9-resumed runs are bit-identical"
rm -rf "$W"
exit 0
