#!/bin/sh
# crash_states.sh — every crash state of a checkpoint transaction, laid down as a run
# folder and proved (docs/robustness.md, "Crash states of a checkpoint transaction").
#
# A straight run of a small scene (150 grains, width 8, 400 steps a cycle, 6 cycles, a
# checkpoint every 2 cycles, checkpoint_keep = 1: three checkpoint transactions, the
# second and third of which prune the one before) is the reference. The same run again,
# under the recording shim (fsrec.so), gives the trace of every file-system operation in
# the run folder; it must equal the reference (the shim changes nothing). crash_replay
# then builds every crash state of the chosen transactions that the crash model allows
# and runs check_state.sh on each state that needs a run.
#
# Usage: crash_states.sh DILATO SERIES_COMPARE CRASH_REPLAY SHIM [--ckpt N]... [--wide]
#        [--jobs J] [--audit N] [--keep DIR]
#   --ckpt N   a transaction: 1 the first checkpoint, 2 the mid-run one (pruning the
#              first), 3 or 0 the final one (to the end of the run: series closed, lease
#              removed); repeatable; default 2
#   --wide     the bench's bound: metadata-loss states combined with every one-file
#              variation
#   --audit N  run every N-th state that another run's read set proves, too (a check of
#              the reduction; 0: none)
#   --keep DIR keep the reference, the trace and the work folders in DIR
set -u
. "$(dirname "$0")/../lib.sh"
BIN=${1:?usage: crash_states.sh DILATO SERIES_COMPARE CRASH_REPLAY SHIM [--ckpt N]... [--wide] [--jobs J]}
CMP=${2:?} REPLAY=${3:?} SHIM=${4:?}
shift 4
CKPTS="" WIDE="" JOBS=2 KEEP="" AUDIT=0
while [ $# -gt 0 ]; do
  case $1 in
    --ckpt) CKPTS="$CKPTS $2"; shift 2 ;;
    --wide) WIDE=--wide; shift ;;
    --jobs) JOBS=$2; shift 2 ;;
    --keep) KEEP=$2; shift 2 ;;
    --audit) AUDIT=$2; shift 2 ;;
    *) echo "$dl_name: unknown option $1" >&2; exit 2 ;;
  esac
done
[ -n "$CKPTS" ] || CKPTS=2
HERE=$(cd "$(dirname "$0")" && pwd)
# AddressSanitizer wants to be first among the libraries; the shim comes before it here
export ASAN_OPTIONS="${ASAN_OPTIONS:-}${ASAN_OPTIONS:+:}verify_asan_link_order=0"
if [ -n "$KEEP" ]; then
  T=$KEEP
  mkdir -p "$T" || exit 2
  dl_work=$T
else
  dl_tmpdir; T=$dl_tmp
fi
cat > "$T/s.cfg" <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
grains = { count = 150; seed = 5; };
container = { width = 8.0; };
deposition = { drag = 3.0; settle_ke = 1e-3; relax_steps = 300; batch = 40; };
cycling = { amplitude = 5e-3; steps_per_cycle = 400; cycles = 6; };
output = { snapshot_every = 1; checkpoint_every = 2; checkpoint_keep = 1; report_seconds = 100; };
CFG
rm -rf "$T/ref" "$T/rec" "$T/rec.trace"
"$BIN" run "$T/s.cfg" --out "$T/ref" --threads 1 > "$T/ref.out" 2>&1 || { cat "$T/ref.out" >&2; fail "the straight run exited $?"; }
FINAL=$(cd "$T/ref/restart" && ls ckpt-*.h5 | tail -1)
[ -n "$FINAL" ] || fail "the straight run left no checkpoint"
DL_FSREC_ROOT="$T/rec" DL_FSREC_LOG="$T/rec.trace" LD_PRELOAD="$SHIM" \
  "$BIN" run "$T/s.cfg" --out "$T/rec" --threads 1 > "$T/rec.out" 2>&1 || { cat "$T/rec.out" >&2; fail "the recorded run exited $?"; }
"$BIN" diff "$T/ref/restart/$FINAL" "$T/rec/restart/$FINAL" > /dev/null 2>&1 || fail "the recorded run's final state differs from the straight run's"
"$CMP" "$T/ref/series.h5" "$T/rec/series.h5" > /dev/null 2>&1 || fail "the recorded run's series differs from the straight run's"
[ -s "$T/rec.trace" ] || fail "the shim recorded nothing (LD_PRELOAD=$SHIM)"
echo "straight run: $(grep -c 'checkpoint .*ckpt-' "$T/ref.out") checkpoints, final $FINAL; recorded run identical; trace $(wc -c < "$T/rec.trace") bytes"
export CRASH_DILATO="$BIN" CRASH_CMP="$CMP" CRASH_SCENE="$T/s.cfg" CRASH_REF="$T/ref" CRASH_FINAL="$FINAL"
status=0
for n in $CKPTS; do
  rm -rf "$T/work$n"
  "$REPLAY" prove "$T/rec.trace" --ckpt "$n" --work "$T/work$n" --jobs "$JOBS" --shim "$SHIM" --audit "$AUDIT" $WIDE \
    -- sh "$HERE/check_state.sh" || status=1
done
exit $status
