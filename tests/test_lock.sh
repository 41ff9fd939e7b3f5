#!/bin/sh
# test_lock.sh — one writer per run folder (src/lock.c, docs/robustness.md "One writer
# per run folder"), with HDF5's own file locking switched off (HDF5_USE_FILE_LOCKING=FALSE
# must not weaken it):
#  1. two runs started together: one exits 5 naming the other's pid, host and start
#     time; the other's checkpoint and series equal a straight run's;
#  2. readers (status, inspect) never take the lock and work while a run holds it;
#  3. SIGKILL leaves no stale lock: a run started at once takes the folder over (named)
#     and finishes with the straight run's state;
#  4. the requeue race: a run that got SIGTERM is writing its last checkpoint when the
#     next starts at once: the next waits for it or starts after it, resumes from that
#     checkpoint, nothing is moved aside, the final state equals the straight run's;
#  5. a holder marked "stopping" (a fake one: flock(1) + a lease) is waited for, a
#     "running" one refused at once, a stopping one that outlasts DILATO_LOCK_WAIT refused;
#  6. the lease alone (no kernel lock, as on Lustre `localflock` across nodes or NFS
#     without a lock manager): a lease from another host whose heartbeat advances keeps
#     a run out; once its heartbeat stops the folder is taken over.
# Usage: test_lock.sh DILATO SERIES_COMPARE
set -u
. "$(dirname "$0")/lib.sh"
BIN=${1:?usage: test_lock.sh DILATO SERIES_COMPARE}
CMP=${2:?usage: test_lock.sh DILATO SERIES_COMPARE}
export HDF5_USE_FILE_LOCKING=FALSE DILATO_LEASE_BEAT=0.2
dl_tmpdir; T=$dl_tmp
BEAT= # the fake remote heartbeat of part 6, stopped at the end whatever happens
dl_cleanup='[ -z "$BEAT" ] || kill $BEAT 2>/dev/null'
cd "$T" || fail "cannot enter $T"
HOST=$(hostname)
cat > s.cfg <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
grains = { count = 240; seed = 7; };
container = { width = 10.0; };
deposition = { drag = 3.0; spin_drag = 3.0; settle_ke = 1e-3; relax_steps = 300; batch = 60; };
cycling = { amplitude = 5e-3; steps_per_cycle = 400; cycles = 6; };
output = { snapshot_every = 1; checkpoint_every = 2; checkpoint_keep = 2; report_seconds = 100; };
CFG
newest() { ls "$1"/restart/ckpt-*.h5 | tail -1; }
same_as_straight_of() { # REFERENCE FOLDER WHAT
  "$BIN" diff "$(newest "$1")" "$(newest "$2")" > /dev/null || fail "$3: final checkpoint differs from the straight run's"
  "$CMP" "$1"/series.h5 "$2"/series.h5 > cmp.out 2>&1 || { cat cmp.out >&2; fail "$3: series differs from the straight run's"; }
  ls "$2" | grep -q "\.old-" && fail "$3: a series was moved aside: $(ls "$2")"
  [ -e "$2/lease" ] && fail "$3: lease left behind after a clean end"
  return 0
}
same_as_straight() { same_as_straight_of R "$1" "$2"; } # FOLDER WHAT
"$BIN" run s.cfg --out R --threads 1 --quiet || fail "straight run exited $?"
[ -e R/lease ] && fail "lease left after a clean end"

# 1. two runs started together, on a scene long enough (40 cycles, a few seconds) that the
# first still runs when the second has waited out its one second of grace: on an idle
# machine s.cfg's 6 cycles take less than that, and the second then rightly finds the
# folder free and continues it
sed 's/cycles = 6;/cycles = 40;/' s.cfg > long.cfg
"$BIN" run long.cfg --out RL --threads 1 --quiet || fail "straight run of long.cfg exited $?"
"$BIN" run long.cfg --out A --threads 1 --quiet 2> a.err & pa=$!
"$BIN" run long.cfg --out A --threads 1 --quiet 2> b.err & pb=$!
wait $pa; ra=$?
wait $pb; rb=$?
if [ $ra -eq 0 ] && [ $rb -eq 5 ]; then won=$pa; lost=b.err
elif [ $ra -eq 5 ] && [ $rb -eq 0 ]; then won=$pb; lost=a.err
else cat a.err b.err >&2; fail "two runs started together: exits $ra and $rb, expected 0 and 5"; fi
grep -q "A is being written by another run (pid $won on $HOST, started 20[0-9-]* [0-9:]* UTC" $lost ||
  { cat $lost >&2; fail "the refusal does not name the holder (pid $won on $HOST, start time)"; }
grep -q "nothing was touched" $lost || fail "the refusal does not say nothing was touched"
same_as_straight_of RL A "two runs started together"
echo "two runs together: one refused (exit 5, holder pid $won on $HOST named), the other exact"

# 2. readers while a run holds the folder
rm -rf A
"$BIN" run s.cfg --out A --threads 1 --quiet 2> a.err & pa=$!
n=0; until [ -e A/lease ] && ls A/restart/ckpt-*.h5 > /dev/null 2>&1; do sleep 0.05; n=$((n + 1)); [ $n -lt 600 ] || fail "no checkpoint"; done
"$BIN" status A > st.out 2>&1 || { cat st.out >&2; fail "dilato status exited $? while a run holds the folder"; }
"$BIN" inspect "$(newest A)" > /dev/null 2>&1 || fail "dilato inspect failed while a run holds the folder"
wait $pa || fail "the run read by status exited $?"
same_as_straight A "run read while it ran"
echo "readers: status and inspect while the run held the folder; the run exact"

# 3. SIGKILL: no stale lock
rm -rf K
"$BIN" run s.cfg --out K --threads 1 --quiet 2> k.err & pk=$!
n=0; until ls K/restart/ckpt-*.h5 > /dev/null 2>&1; do sleep 0.05; n=$((n + 1)); [ $n -lt 600 ] || fail "no checkpoint"; done
kill -KILL $pk; wait $pk 2>/dev/null
[ -e K/lease ] || fail "SIGKILL: expected the dead writer's lease to be left"
"$BIN" run s.cfg --out K --threads 1 2> k2.err || { cat k2.err >&2; fail "run after SIGKILL exited $?"; }
grep -q "previous writer of K (pid $pk on $HOST" k2.err || { cat k2.err >&2; fail "takeover after SIGKILL not named"; }
grep -q "resuming from" k2.err || fail "the run after SIGKILL did not resume"
same_as_straight K "after SIGKILL"
echo "SIGKILL: no stale lock; the next run took over (named pid $pk) and resumed exactly"

# 4. the requeue race: SIGTERM, and the next run at once
waited=0
for i in 1 2; do
  rm -rf Q
  "$BIN" run s.cfg --out Q --threads 1 --quiet 2> q1.err & pq=$!
  n=0; until ls Q/restart/ckpt-*.h5 > /dev/null 2>&1; do sleep 0.02; n=$((n + 1)); [ $n -lt 1500 ] || fail "no checkpoint"; done
  kill -TERM $pq
  "$BIN" run s.cfg --out Q --threads 1 2> q2.err; r2=$?
  wait $pq; r1=$?
  [ $r1 -eq 75 ] || [ $r1 -eq 0 ] || { cat q1.err >&2; fail "requeue race: the old job exited $r1"; }
  [ $r2 -eq 0 ] || { cat q2.err >&2; fail "requeue race: the new job exited $r2 (expected to wait or start after)"; }
  same_as_straight Q "requeue race"
  grep -q "waited [0-9.]* s for the previous writer" q2.err && waited=$((waited + 1))
done
echo "requeue race: 2 times the new job resumed exactly ($waited of them waited for the old job's last checkpoint)"

# 5. a fake holder on this host: flock(1) holds the kernel lock, a lease names it
fake_holder() { # DIR STATE SECONDS: hold DIR for SECONDS with a lease in STATE
  mkdir -p "$1"
  flock "$1/lock" sh -c 'sleep '"$3"'; rm -f "'"$1"'/lease"' & FH=$!
  sleep 0.2
  pst=$(awk '{ s = $0; sub(/.*\) /, "", s); split(s, f, " "); print f[20] }' /proc/$FH/stat)
  printf 'host = %s\npid = %s\npid_start = %s\nstart = %s\nheartbeat = %s\nbeat = 5\nstate = %s\nkernel_lock = 1\nrunner = fake\n' \
    "$HOST" $FH "$pst" "$(date +%s)" "$(date +%s)" "$2" > "$1/lease"
}
rm -rf F
fake_holder F running 30
t0=$(date +%s)
"$BIN" run s.cfg --out F --threads 1 --quiet 2> f.err; rf=$?
[ $rf -eq 5 ] || { cat f.err >&2; fail "a running holder: exit $rf, expected 5"; }
[ $(( $(date +%s) - t0 )) -le 5 ] || fail "a running holder: not refused at once"
grep -q "pid $FH on $HOST" f.err || { cat f.err >&2; fail "a running holder: not named"; }
[ "$(ls F)" = "lease
lock" ] || fail "a refused run touched the folder: $(ls F)"
kill $FH 2>/dev/null; wait $FH 2>/dev/null
rm -rf F
fake_holder F stopping 2
"$BIN" run s.cfg --out F --threads 1 2> f.err || { cat f.err >&2; fail "a stopping holder: the next run exited $?"; }
grep -q "waited [0-9.]* s for the previous writer of F (pid $FH on $HOST" f.err || { cat f.err >&2; fail "no wait for a stopping holder"; }
wait $FH 2>/dev/null
same_as_straight F "after waiting for a stopping holder"
rm -rf F
fake_holder F stopping 20
DILATO_LOCK_WAIT=1 "$BIN" run s.cfg --out F --threads 1 --quiet 2> f.err; rf=$?
[ $rf -eq 5 ] || { cat f.err >&2; fail "a stopping holder beyond DILATO_LOCK_WAIT: exit $rf, expected 5"; }
grep -q "waited for its last checkpoint" f.err || { cat f.err >&2; fail "the refusal after waiting does not say so"; }
kill $FH 2>/dev/null; wait $FH 2>/dev/null
echo "fake holders: running refused at once, stopping waited for (2 s), stopping beyond DILATO_LOCK_WAIT=1 refused"

# 6. the lease alone: a holder on another host, no kernel lock
rm -rf N; mkdir N
beat() { # keep a lease from node-b fresh, as its heartbeat thread would
  st=$(date +%s)
  while :; do
    printf 'host = node-b\npid = 4242\npid_start = 1\nstart = %s\nheartbeat = %s\nbeat = 0.2\nstate = running\nkernel_lock = 0\nrunner = slurm 99 99_0\n' \
      "$st" "$(date +%s.%N)" > N/lease.tmp && mv N/lease.tmp N/lease
    sleep 0.1
  done
}
beat & BEAT=$!
sleep 0.3
"$BIN" run s.cfg --out N --threads 1 --quiet 2> n.err; rn=$?
[ $rn -eq 5 ] || { cat n.err >&2; fail "a live lease from another host (no kernel lock): exit $rn, expected 5"; }
grep -q "pid 4242 on node-b, started .*runner slurm 99 99_0" n.err || { cat n.err >&2; fail "the remote holder is not named"; }
"$BIN" status N > /dev/null 2>&1
kill $BEAT; wait $BEAT 2>/dev/null; BEAT=
"$BIN" run s.cfg --out N --threads 1 2> n.err || { cat n.err >&2; fail "after the remote heartbeat stopped: exit $?"; }
grep -q "previous writer of N (pid 4242 on node-b" n.err || { cat n.err >&2; fail "remote takeover not named"; }
[ -e N/lease.stale ] || fail "the stale remote lease was not kept aside"
same_as_straight N "after a remote holder stopped beating"
echo "lease alone: a beating lease from node-b kept the run out (exit 5); once it stopped beating, taken over"
echo "ok"
