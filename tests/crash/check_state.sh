#!/bin/sh
# check_state.sh — prove one crash state (run by crash_replay prove, once per state that
# needs a run; docs/robustness.md, "Crash states of a checkpoint transaction").
# The state's folder is CRASH_DIR (absent when the crash came before the run made it);
# CRASH_EXPECT is the newest checkpoint it holds intact, or "none". The same command as
# the straight run, then:
#   - it exits 0 (a state with no intact checkpoint starts afresh: no refusal needed);
#   - it resumed from CRASH_EXPECT (a valid checkpoint is never passed over), or, with
#     "none", from no checkpoint at all;
#   - its final checkpoint has the straight run's bits (dilato diff), and its series
#     every frame of the straight run's, no more, no fewer (series_compare).
# Usage (environment): CRASH_DILATO CRASH_CMP CRASH_SCENE CRASH_REF CRASH_FINAL
set -u
. "$(dirname "$0")/../lib.sh"
dl_name="check_state.sh [${CRASH_STATE:-?}]"
D=${CRASH_DIR:?} EXPECT=${CRASH_EXPECT:?}
out=$D.run
"$CRASH_DILATO" run "$CRASH_SCENE" --out "$D" --threads 1 > "$out" 2>&1
rc=$?
[ $rc -eq 0 ] || { cat "$out"; fail "dilato run exited $rc"; }
from=$(sed -n 's/.*resuming from \([^ ]*\) (step.*/\1/p; s/.* is complete: \([^ ]*\) is at its end.*/\1/p' "$out" | head -1)
if [ "$EXPECT" = none ]; then
  [ -z "$from" ] || { cat "$out"; fail "resumed from $from, but the state holds no intact checkpoint"; }
else
  [ "$from" = "$D/restart/$EXPECT" ] ||
    { cat "$out"; fail "resumed from '${from:-no checkpoint}', but the newest intact checkpoint is $EXPECT"; }
fi
"$CRASH_DILATO" diff "$CRASH_REF/restart/$CRASH_FINAL" "$D/restart/$CRASH_FINAL" > "$out.diff" 2>&1 ||
  { cat "$out" "$out.diff"; fail "the final checkpoint differs from the straight run's"; }
"$CRASH_CMP" "$CRASH_REF/series.h5" "$D/series.h5" > "$out.cmp" 2>&1 ||
  { cat "$out" "$out.cmp"; fail "the series differs from the straight run's"; }
echo "ok [${CRASH_STATE:-?}] from ${from:-a fresh start}: $(cat "$out.cmp")"
rm -f "$out" "$out.diff" "$out.cmp"
exit 0
