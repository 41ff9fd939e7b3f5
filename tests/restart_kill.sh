#!/bin/sh
# restart_kill.sh — process-level resume of `dilato run` (docs/model.md §7 rule 5, §8).
# A straight run A; run B stopped by SIGTERM (exit 75, checkpoint written) and rerun;
# run C killed with kill -9 at pseudo-random moments (some in the middle of writing a
# checkpoint: they are written every 0.18 s of wall time) and rerun until done, alternating 1 and 2
# threads; run D resumes after its series file was damaged, run E after it was deleted. The final checkpoints must be
# bit-identical (`dilato diff` exit 0) and the snapshot series identical: frame count, steps
# and every value compared by series_compare (h5diff 1.10 exits 0 for "not comparable"
# datasets, e.g. 60 vs 61 frames, so its status alone cannot see a missing frame), and
# every surviving checkpoint must verify. The series stores the contact network
# (output.contacts), so a resume must cut and continue its flat datasets too.
# Usage: restart_kill.sh PATH/TO/dilato PATH/TO/series_compare
set -u
. "$(dirname "$0")/lib.sh"
BIN=${1:?usage: restart_kill.sh DILATO SERIES_COMPARE}
CMP=${2:?usage: restart_kill.sh DILATO SERIES_COMPARE}
dl_tmpdir; W=$dl_tmp
cat > "$W/scene.cfg" <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
grains = { count = 240; seed = 7; };
container = { width = 10.0; };
deposition = { drag = 3.0; spin_drag = 3.0; settle_ke = 1e-3; relax_steps = 300; batch = 60; };
cycling = { amplitude = 5e-3; steps_per_cycle = 400; cycles = 90; };
output = { snapshot_every = 1; checkpoint_every = 3; checkpoint_minutes = 0.003; checkpoint_keep = 2;
           report_seconds = 100; contacts = true; };
CFG

t0=$(date +%s.%N)
"$BIN" run --out "$W/A" --threads 1 --quiet "$W/scene.cfg" || fail "straight run exited $?"
t1=$(date +%s.%N)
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

# C: kill -9 at several moments: fixed fractions of the straight run's wall time TA (so the
# kills land inside the run on a fast build and under the sanitizers alike)
kills=0
for f in 0.2 0.1 0.3 0.07 0.25 0.15 0.04 0.18; do
  d=$(awk -v a="$t0" -v b="$t1" -v f="$f" 'BEGIN { printf "%.3f", (b - a) * f }')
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

# D: the series damaged behind the run's back (a kill -9 in the middle of a frame write can
# leave an HDF5 file unreadable; here: its second half is lost): the rerun keeps the damaged
# file as series.h5.before-resume and continues from the copy of the series taken at the last checkpoint
"$BIN" run --out "$W/D" --threads 1 --quiet --until-cycle 12 "$W/scene.cfg" || fail "D: run to cycle 12 exited $?"
[ -f "$W/D/restart/series-backup.h5" ] || fail "D: no series copy beside the checkpoints"
cp "$W/D/restart/series-backup.h5" "$W/D-cycle12.h5"
sz=$(wc -c < "$W/D/series.h5")
truncate -s $((sz / 2)) "$W/D/series.h5" || fail "D: cannot truncate the series"
"$BIN" run --out "$W/D" --threads 2 "$W/scene.cfg" 2> "$W/D.log" || { cat "$W/D.log" >&2; fail "D: rerun with a damaged series exited $?"; }
grep -q "series continued from .*series-backup.h5" "$W/D.log" || { cat "$W/D.log" >&2; fail "D: the rerun did not report the series copy"; }
[ -f "$W/D/series.h5.before-resume" ] || fail "D: the damaged series was not kept"
echo "damaged series: kept as series.h5.before-resume, continued from the checkpoint's copy"
# E: the series deleted: restored from the copy as well
"$BIN" run --out "$W/E" --threads 1 --quiet --until-cycle 12 "$W/scene.cfg" || fail "E: run to cycle 12 exited $?"
rm -f "$W/E/series.h5"
"$BIN" run --out "$W/E" --threads 1 --quiet "$W/scene.cfg" 2> "$W/E.log" || { cat "$W/E.log" >&2; fail "E: rerun without a series exited $?"; }
grep -q "series.h5 was missing" "$W/E.log" || { cat "$W/E.log" >&2; fail "E: the rerun did not report the missing series"; }

for X in B C D E; do
  finalX=$(ls "$W"/$X/restart/ckpt-*.h5 | tail -n 1)
  [ "$(basename "$finalX")" = "$(basename "$finalA")" ] || fail "$X final $(basename "$finalX") != $(basename "$finalA")"
  "$BIN" diff "$finalA" "$finalX" > "$W/diff-$X.txt"
  rc=$?
  [ $rc -eq 0 ] || { cat "$W/diff-$X.txt" >&2; fail "$X: final state differs (dilato diff exit $rc)"; }
  for f in "$W"/$X/restart/ckpt-*.h5; do
    "$BIN" inspect "$f" > /dev/null 2>&1 || fail "$f does not verify"
  done
  "$CMP" "$W/A/series.h5" "$W/$X/series.h5" > "$W/cmp-$X.txt" 2>&1 || {
    cat "$W/cmp-$X.txt" >&2; fail "$X: snapshot series differs (frame count, steps or values)"; }
  if command -v h5diff > /dev/null 2>&1; then
    h5diff "$W/A/series.h5" "$W/$X/series.h5" > "$W/h5diff-$X.txt" 2>&1 || {
      head -20 "$W/h5diff-$X.txt" >&2; fail "$X: snapshot series differs"; }
  fi
done
# the comparison must see missing frames (the series at cycle 12 against the whole run)
"$CMP" "$W/A/series.h5" "$W/D-cycle12.h5" > "$W/cmp-short.txt" 2>&1
rc=$?
[ $rc -eq 1 ] && grep -q "frames" "$W/cmp-short.txt" || { cat "$W/cmp-short.txt" >&2; fail "series_compare missed missing frames (exit $rc)"; }
grep -q "contacts identical" "$W/cmp-B.txt" || fail "series_compare did not compare the contact network"
echo "series: $(cat "$W/cmp-B.txt" | tr '\n' ' '); a series short of frames is caught: $(cat "$W/cmp-short.txt")"
# diff must say so when states differ
"$BIN" diff "$finalA" "$(ls "$W"/A/restart/ckpt-*.h5 | head -n 1)" > /dev/null
rc=$?
[ $rc -eq 4 ] || fail "dilato diff of different states exited $rc, expected 4"
"$BIN" inspect "$W/scene.cfg" > /dev/null 2>&1 && fail "inspect accepted a text file"
echo "ok: straight, SIGTERM-resumed, kill-9-resumed and damaged-series runs are bit-identical"
exit 0
