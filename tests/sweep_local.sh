#!/bin/sh
# sweep_local.sh — `dilato sweep` without Slurm, on tiny scenes (seconds):
#  expand (an invalid point refused before anything is written; re-expanding identical is
#  a no-op, a changed physics parameter refused), `sweep local -j 2` stopped by SIGTERM
#  (points checkpoint, exit 75) and rerun to completion, a point's final checkpoint
#  bit-identical to a straight `dilato run` of its scene, `sweep status`, a failing point
#  reported with its message, and the analysis tools given the sweep folder.
# Usage: sweep_local.sh PATH/TO/dilato BINDIR
set -u
. "$(dirname "$0")/lib.sh"
BIN=${1:?usage: sweep_local.sh DILATO BINDIR}
BINDIR=${2:?usage: sweep_local.sh DILATO BINDIR}
dl_tmpdir; W=$dl_tmp
cd "$W" || fail "cannot enter $W"
cat > tiny.cfg <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
grains = { count = 150; seed = 3; };
container = { width = 8.0; };
deposition = { drag = 3.0; settle_ke = 1e-3; relax_steps = 300; batch = 40; };
cycling = { amplitude = 5e-3; steps_per_cycle = 400; cycles = 60; };
output = { snapshot_every = 1; checkpoint_every = 2; checkpoint_minutes = 0; report_seconds = 100; };
CFG
cat > sweep.cfg <<'CFG'
base = "tiny.cfg";
mode = "cross";
vary = ( { key = "cycling.amplitude"; values = [1e-3, 5e-3]; },
         { key = "contact.mu"; logspace = [0.1, 1.0, 2]; } );
CFG
# an invalid point: refused with the point and the scene message, nothing written
sed 's/5e-3\]/0.5]/' sweep.cfg > bad.cfg
"$BIN" sweep expand bad.cfg --out BAD > bad.out 2> bad.err && fail "invalid point accepted"
grep -q "point p00[23] (cycling.amplitude = 0.5, contact.mu = " bad.err || { cat bad.err; fail "message lacks the point"; }
grep -q "cycling.amplitude = 0.5: must be" bad.err || { cat bad.err; fail "message lacks the scene's message"; }
[ -e BAD/points ] || [ -e BAD/index.tsv ] && fail "files written for an invalid sweep"

"$BIN" sweep expand sweep.cfg --out S > expand.out || fail "expand exited $?"
[ "$(wc -l < S/index.tsv)" -eq 5 ] || fail "index.tsv: expected a header and 4 points"
head -1 S/index.tsv | grep -q "^point	folder	cycling.amplitude	contact.mu$" || fail "index header"
grep -q "^p003	points/p003	0.005	1$" S/index.tsv || fail "index row p003"
for p in p000 p001 p002 p003; do "$BIN" check S/points/$p/scene.cfg > /dev/null || fail "$p scene invalid"; done
"$BIN" sweep status S | grep -q "4 pending" || fail "status before running"

# local, stopped by SIGTERM after the first checkpoints appear, then rerun
"$BIN" sweep local sweep.cfg --out S -j 2 > local1.out 2>&1 &
pid=$!
i=0
while [ $i -lt 200 ] && ! ls S/points/p000/restart/ckpt-*.h5 > /dev/null 2>&1; do sleep 0.1; i=$((i + 1)); done
kill -TERM $pid
wait $pid
rc=$?
[ $rc -eq 75 ] || { cat local1.out; fail "sweep local after SIGTERM exited $rc, expected 75"; }
grep -q "stopped with a checkpoint" local1.out || { cat local1.out; fail "no point reported stopped"; }
"$BIN" sweep status S > status1.out
grep -q "stopped" status1.out || { cat status1.out; fail "status does not show the stopped points"; }
# a changed physics parameter is refused before anything runs; the same sweep is a no-op
sed 's/0.1, 1.0, 2/0.2, 1.0, 2/' sweep.cfg > changed.cfg
"$BIN" sweep local changed.cfg --out S > changed.out 2>&1 && fail "changed sweep accepted over existing runs"
grep -q "differs from point p000 .* in physics (.*contact.mu)" changed.out || { cat changed.out; fail "changed-sweep message"; }
"$BIN" sweep local sweep.cfg --out S -j 2 > local2.out 2>&1 || { cat local2.out; fail "rerun of sweep local exited $?"; }
grep -q "4 points (0 written, 0 updated, 4 unchanged)" local2.out || fail "re-expansion was not a no-op"
grep -q "resuming from" S/points/p000/run.log || fail "p000 did not resume from its checkpoint"
"$BIN" sweep status S > status2.out
cat status2.out
grep -q "4 points: 0 pending, 0 running, 0 stopped, 4 done, 0 failed" status2.out || fail "status after the sweep"
grep -q "^p001 .* 60/60 " status2.out || fail "status: cycles done/planned"
# a third run has nothing left to do
"$BIN" sweep local sweep.cfg --out S > local3.out 2>&1 || fail "third run exited $?"
grep -q "0 done now, 4 done before" local3.out || { cat local3.out; fail "done points were rerun"; }

# the interrupted-and-resumed point equals a straight run of its scene
"$BIN" run S/points/p000/scene.cfg --out straight --threads 1 --quiet || fail "straight run exited $?"
a=$(ls straight/restart/ckpt-*.h5 | tail -n 1)
b=$(ls S/points/p000/restart/ckpt-*.h5 | tail -n 1)
[ "$(basename "$a")" = "$(basename "$b")" ] || fail "final checkpoints $(basename "$a") vs $(basename "$b")"
"$BIN" diff "$a" "$b" > diff.out || { cat diff.out; fail "resumed sweep point differs from a straight run"; }

# a failing point: state failed with its message
cat > fsweep.cfg <<'CFG'
base = "tiny.cfg";
vary = ( { key = "deposition.max_steps"; values = [5, 2000000]; } );
CFG
"$BIN" sweep local fsweep.cfg --out F -j 2 > flocal.out 2>&1 && fail "a failing point did not fail the sweep"
"$BIN" sweep status F > fstatus.out
cat fstatus.out
grep -q "^p000 .*failed (exit [0-9]*): run stopped: deposition did not settle" fstatus.out || fail "status of the failing point"
grep -q "^p001 .*done" fstatus.out || fail "the other point of the failing sweep"

# analysis tools take the sweep folder
"$BINDIR/dilato-compaction" --no-plot S > comp.out 2>&1 || { cat comp.out; fail "dilato-compaction on a sweep folder"; }
[ "$(grep -c '^p00' S/analysis/compaction_summary.tsv)" -eq 4 ] || fail "compaction summary: expected 4 points"
for p in p000 p001 p002 p003; do [ -s S/analysis/compaction_$p.tsv ] || fail "no compaction_$p.tsv"; done
# two folders; F's failed point has no series and is left out
"$BINDIR/dilato-compaction" --no-plot --out both S F > both.out 2>&1 || { cat both.out; fail "two sweep folders"; }
[ "$(grep -c '^p00' both/compaction_summary.tsv)" -eq 5 ] || fail "two sweep folders: expected 5 series"
# the example sweep expands (validates its 9 points)
if [ -n "${DILATO_SOURCE_DIR:-}" ]; then
  "$BIN" sweep expand "$DILATO_SOURCE_DIR/examples/sweep/sweep.cfg" --out EX > ex.out 2>&1 || { cat ex.out; fail "examples/sweep/sweep.cfg"; }
  [ "$(wc -l < EX/index.tsv)" -eq 10 ] || fail "examples/sweep: expected 9 points"
fi
echo "ok: expand, local (stopped and resumed, bit-identical), status, failure, analysis"
exit 0
