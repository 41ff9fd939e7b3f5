#!/bin/sh
# test_signals.sh — SIGTERM, SIGINT and SIGUSR1 at any moment exit 75.
# 1. During start-up: while a 400000-grain scene is being set up (before the run loop
#    exists), each signal at several delays must give exit 75 and "nothing to save"
#    (or, if the loop was reached, a checkpoint and 75) — never 143, 130 or 138.
# 2. During a resume's start-up (checkpoint verification in a child, series copy), the
#    same; the rerun then finishes with the straight run's final state (dilato diff).
# A signal that lands while the dynamic loader is still mapping the libraries (before
# dilato's first instruction, a few ms) cannot be caught; the delays start after that.
# Usage: test_signals.sh DILATO
set -u
. "$(dirname "$0")/lib.sh"
BIN=${1:?usage: test_signals.sh DILATO}
dl_tmpdir; T=$dl_tmp
# Wait until PID has its signal handlers (bit 15, SIGTERM, in /proc/PID/status SigCgt): a
# signal sent before the program's first instruction (exec, the dynamic loader, a
# sanitizer's start-up on a loaded machine) meets the default action, which no program can
# change; the delays below count from there.
caught() {
  _ci=0
  while [ $_ci -lt 500 ]; do
    _cm=$(awk '/^SigCgt:/ { print $2 }' "/proc/$1/status" 2>/dev/null) || return 0
    [ -n "$_cm" ] || return 0
    [ $(( 0x$_cm & 0x4000 )) -ne 0 ] && return 0
    sleep 0.01; _ci=$((_ci + 1))
  done
}
cat > "$T/big.cfg" <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
grains = { count = 400000; seed = 3; };
container = { width = 400.0; };
cycling = { amplitude = 5e-3; steps_per_cycle = 400; cycles = 2; };
output = { report_seconds = 100; };
CFG
n=0
for sig in TERM INT USR1; do
  for d in 0.15 0.3 0.6; do
    rm -rf "$T/big"
    "$BIN" run "$T/big.cfg" --out "$T/big" --threads 1 --quiet 2> "$T/err" &
    pid=$!
    caught $pid
    sleep $d
    kill -$sig $pid 2>/dev/null
    wait $pid
    rc=$?
    [ $rc -eq 75 ] || { cat "$T/err" >&2; fail "SIG$sig after ${d} s of start-up: exit $rc, expected 75"; }
    grep -q "nothing to save\|writing a checkpoint" "$T/err" || { cat "$T/err" >&2; fail "SIG$sig: no message"; }
    n=$((n + 1))
  done
done
echo "start-up: $n signals (TERM, INT, USR1 at 0.15, 0.3, 0.6 s), each exit 75"

cat > "$T/s.cfg" <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
grains = { count = 240; seed = 7; };
container = { width = 10.0; };
deposition = { drag = 3.0; spin_drag = 3.0; settle_ke = 1e-3; relax_steps = 300; batch = 60; };
cycling = { amplitude = 5e-3; steps_per_cycle = 400; cycles = 6; };
output = { snapshot_every = 1; checkpoint_every = 2; checkpoint_keep = 2; report_seconds = 100; };
CFG
"$BIN" run "$T/s.cfg" --out "$T/A" --threads 1 --quiet || fail "straight run exited $?"
"$BIN" run "$T/s.cfg" --out "$T/B" --threads 1 --quiet --until-cycle 2 || fail "run to cycle 2 exited $?"
m=0
for sig in TERM USR1 INT; do
  for d in 0.1 0.2 0.35; do
    "$BIN" run "$T/s.cfg" --out "$T/B" --threads 1 --quiet --until-cycle 3 2> "$T/err" &
    pid=$!
    caught $pid
    sleep $d
    kill -$sig $pid 2>/dev/null
    wait $pid
    rc=$?
    # 0: it finished first; 75: stopped (with or without a new checkpoint)
    [ $rc -eq 75 ] || [ $rc -eq 0 ] || { cat "$T/err" >&2; fail "resume, SIG$sig at ${d} s: exit $rc"; }
    [ $rc -eq 75 ] && m=$((m + 1))
  done
done
"$BIN" run "$T/s.cfg" --out "$T/B" --threads 1 --quiet || fail "final rerun exited $?"
a=$(ls "$T"/A/restart/ckpt-*.h5 | tail -n 1)
b=$(ls "$T"/B/restart/ckpt-*.h5 | tail -n 1)
"$BIN" diff "$a" "$b" > "$T/diff" || { cat "$T/diff" >&2; fail "the signalled resumes changed the final state"; }
echo "resume start-up: $m of 9 signals landed (exit 75), the rest finished (exit 0); final state bit-identical"
exit 0
