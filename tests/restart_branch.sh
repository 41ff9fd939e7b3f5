#!/bin/sh
# restart_branch.sh — branching at the process level (grains.from, docs/scene.md).
# A deposition run D (no cycles); a branch B of D's run folder at an amplitude of its own,
# run straight; the same branch B2 stopped by SIGTERM and rerun with the same command. B and
# B2 must end bit-identical (`dilato diff`), with the same number of series frames and the
# same frames (h5diff on equal shapes), and B's series and checkpoint must carry the
# provenance lines. A branch run in a sweep (relative grains.from in the base scene) must
# resolve its source and run. A branch of a run still depositing is refused, naming it.
# Usage: restart_branch.sh PATH/TO/dilato
set -u
. "$(dirname "$0")/lib.sh"
BIN=${1:?usage: restart_branch.sh DILATO}
dl_tmpdir; W=$dl_tmp
cat > "$W/deposit.cfg" <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
grains = { count = 160; seed = 11; };
container = { width = 8.0; };
deposition = { drag = 3.0; settle_ke = 1e-3; relax_steps = 300; batch = 40; };
cycling = { amplitude = 0.0; steps_per_cycle = 400; cycles = 0; };
output = { checkpoint_every = 0; checkpoint_minutes = 0; report_seconds = 100; };
CFG
mkdir -p "$W/b"
cat > "$W/b/branch.cfg" <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "dilation"];
grains = { from = "../D"; };
container = { width = 8.0; };
cycling = { amplitude = 5e-3; steps_per_cycle = 400; cycles = 60; };
output = { snapshot_every = 1; checkpoint_every = 5; checkpoint_minutes = 0.003; checkpoint_keep = 2;
           report_seconds = 100; };
CFG
"$BIN" run "$W/deposit.cfg" --out "$W/D" --threads 1 --quiet || fail "deposition exited $?"
"$BIN" check "$W/b/branch.cfg" > "$W/check.txt" || fail "dilato check refused the branch: $(cat "$W/check.txt")"
grep -q "branches from .*/D/restart/ckpt-.*at step" "$W/check.txt" || fail "check does not name the source: $(cat "$W/check.txt")"
"$BIN" run "$W/b/branch.cfg" --out "$W/B" --threads 1 --quiet || fail "straight branch exited $?"

# B2: SIGTERM while running, then the same command
"$BIN" run "$W/b/branch.cfg" --out "$W/B2" --threads 2 --quiet &
pid=$!
sleep 0.5
kill -TERM $pid 2>/dev/null
wait $pid
rc=$?
[ $rc -eq 75 ] || [ $rc -eq 0 ] || fail "SIGTERM: exit $rc, expected 75"
[ $rc -eq 75 ] && echo "SIGTERM: exit 75 with a checkpoint"
"$BIN" run "$W/b/branch.cfg" --out "$W/B2" --threads 1 --quiet || fail "rerun after SIGTERM exited $?"
fa=$(ls "$W"/B/restart/ckpt-*.h5 | tail -n 1)
fb=$(ls "$W"/B2/restart/ckpt-*.h5 | tail -n 1)
[ "$(basename "$fa")" = "$(basename "$fb")" ] || fail "final checkpoints at different steps: $fa $fb"
"$BIN" diff "$fa" "$fb" > "$W/diff.txt" || fail "resumed branch differs: $(cat "$W/diff.txt")"
# series: same frame count (h5diff 1.10 exits 0 for datasets of different shapes), same frames
na=$(h5dump -H -d /particles/grains/position/step "$W/B/series.h5" | sed -n 's/.*DATASPACE  SIMPLE { ( \([0-9]*\) ).*/\1/p')
nb=$(h5dump -H -d /particles/grains/position/step "$W/B2/series.h5" | sed -n 's/.*DATASPACE  SIMPLE { ( \([0-9]*\) ).*/\1/p')
[ -n "$na" ] && [ "$na" = "$nb" ] || fail "series frames: straight $na, resumed $nb"
[ "$na" = 61 ] || fail "series frames: $na, expected 61 (cycle 0 and one per cycle)"
h5diff "$W/B/series.h5" "$W/B2/series.h5" /particles/grains/position/value > "$W/h5diff.txt" ||
  fail "series positions differ: $(head -5 "$W/h5diff.txt")"
# provenance in the checkpoint and in the series
"$BIN" inspect "$fa" | grep -q '^# dilato branch: from ".*/D/restart/ckpt-[0-9]*.h5" step [0-9]* cycle 0 phase 0.000000 state hash' ||
  fail "checkpoint scene text has no provenance line"
"$BIN" inspect "$fa" | grep -q '^# dilato branch: physics that differs from the source: cycling.amplitude$' ||
  fail "checkpoint scene text does not name the changed physics"
h5dump -a /parameters/dilato/scene "$W/B/series.h5" 2>/dev/null | grep -q 'dilato branch: from' ||
  h5dump "$W/B/series.h5" 2>/dev/null | grep -q 'dilato branch: from' || fail "series has no provenance line"
echo "branch: straight and SIGTERM-resumed branches bit-identical, $na frames each, provenance recorded"

# a branch inside a sweep: the base's relative grains.from resolves against the base's folder
cat > "$W/b/sweep.cfg" <<'CFG'
base = "branch.cfg";
vary = ( { key = "cycling.amplitude"; values = [1e-3, 2e-3]; }, { key = "cycling.cycles"; values = [3]; } );
CFG
"$BIN" sweep local "$W/b/sweep.cfg" --out "$W/S" -j 2 --threads 1 > "$W/sweep.txt" 2>&1 || fail "sweep of branches: $(tail -3 "$W/sweep.txt")"
grep -q "from = \"$W/b/../D\"" "$W/S/points/p000/scene.cfg" || fail "sweep point does not hold the absolute source: $(grep from "$W/S/points/p000/scene.cfg")"
echo "branch: a sweep of two branches ran"

# a source still depositing is refused with a message naming grains.from
"$BIN" run "$W/deposit.cfg" --out "$W/E" --threads 1 --quiet &
pid=$!
sleep 0.3
kill -TERM $pid 2>/dev/null
wait $pid
rc=$?
if [ $rc -eq 75 ]; then
  sed "s|\.\./D|../E|" "$W/b/branch.cfg" > "$W/b/early.cfg"
  "$BIN" run "$W/b/early.cfg" --out "$W/X" --quiet 2> "$W/early.txt" && fail "a branch of a depositing run was accepted"
  grep -q "grains.from: cannot branch from grains.from = .*: the source is still depositing" "$W/early.txt" ||
    fail "refusal does not say why: $(cat "$W/early.txt")"
  echo "branch: a source still depositing is refused"
else
  echo "branch: deposition finished before the signal (exit $rc): refusal not exercised"
fi
echo "restart_branch: all passed"
