#!/bin/sh
# bench/crash_states.sh — the crash-state enumeration of tests/crash/ (docs/robustness.md,
# "Crash states of a checkpoint transaction") over every checkpoint transaction of the
# test's run: the first checkpoint (from the empty folder: the rain-in, the series'
# creation), the mid-run one (it prunes the first), and the final one (to the end of the
# run: the series closed, the lease removed). With the wider bound (every namespace-loss
# state combined with every one-file variation) and audits of the read-set reduction
# (every 50th state proved by another run's read set is run as well). Prints a table with
# the machine, the commit and the wall time of each transaction (one pass: what matters
# is the counts, which change only when the run's timing adds operations, such as a lease
# heartbeat every 5 s of a slow run).
# --quick: the final transaction with the test's bound and a few audits (ctest
# bench_crash_states_quick), so that the transaction where a bug was found stays in CI.
# Usage: sh bench/crash_states.sh [--quick] [--build DIR] [--jobs J] [--out FILE]
set -u
HERE=$(cd "$(dirname "$0")" && pwd)
BUILD=$HERE/../build QUICK=0 JOBS=2 OUT=""
while [ $# -gt 0 ]; do
  case $1 in
    --quick) QUICK=1; shift ;;
    --build) BUILD=$2; shift 2 ;;
    --jobs) JOBS=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    *) echo "usage: sh bench/crash_states.sh [--quick] [--build DIR] [--jobs J] [--out FILE]" >&2; exit 2 ;;
  esac
done
BIN=$BUILD/dilato CMP=$BUILD/tests/series_compare REPLAY=$BUILD/tests/crash_replay SHIM=$BUILD/tests/libdl_fsrec.so
for f in "$BIN" "$CMP" "$REPLAY" "$SHIM"; do
  [ -e "$f" ] || { echo "bench/crash_states.sh: $f is missing: build the tests first (cmake --build $BUILD)" >&2; exit 2; }
done
T=$(mktemp -d /tmp/dilato-crash-bench.XXXXXX)
trap 'rm -rf "$T"' EXIT
if [ $QUICK -eq 1 ]; then
  set -- --ckpt 3 --audit 200
else
  set -- --ckpt 1 --ckpt 2 --ckpt 3 --wide --audit 50
fi
t0=$(date +%s)
sh "$HERE/../tests/crash/crash_states.sh" "$BIN" "$CMP" "$REPLAY" "$SHIM" --jobs "$JOBS" --keep "$T/k" "$@" > "$T/log" 2>&1
status=$?
t1=$(date +%s)
{
  echo "# crash states of the checkpoint transactions (bench/crash_states.sh$( [ $QUICK -eq 1 ] && echo ' --quick'))"
  echo "# host $(hostname), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), $(date -u '+%Y-%m-%d %H:%M UTC'), commit $(git -C "$HERE/.." rev-parse --short HEAD 2>/dev/null || echo unknown)"
  grep '^straight run' "$T/log"
  echo
  echo "| transaction | crash points | states | runs (audits) | fresh starts expected | failed | proved | seconds |"
  echo "|---|---|---|---|---|---|---|---|"
  awk '
    /^transaction / { name = $2; pts = $7; ops = $9 }
    /^states: / { st = $2 }
    /^runs: / { runs = $2; au = $3; sub(/\(/, "", au) }
    /^states without an intact/ { fresh = $NF }
    /^failed: / { failed = $2; secs = $(NF - 1) }
    /^proved: / { printf "| %s of 3 | %s of %s | %s | %s (%s) | %s | %s | %s | %s |\n", name, pts, ops, st, runs, au, fresh, failed, $2, secs }
  ' "$T/log"
  echo
  awk '/^transaction / { t = $2 } /^read by the checks/ { print "transaction " t ": " $0 }' "$T/log"
  echo "total wall time $((t1 - t0)) s; exit status $status"
} > "$T/table"
cat "$T/table"
[ -n "$OUT" ] && cp "$T/table" "$OUT"
[ $status -eq 0 ] ||
  { echo "failures:" >&2; grep -E '^FAIL|^crash_states\.sh: |^  \|' "$T/log" | head -60 >&2; }
exit $status
