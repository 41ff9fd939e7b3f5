#!/bin/sh
# test_lock_sweep.sh — a sweep whose points are started twice: two `dilato sweep local`
# on the same sweep folder at once. A point folder is a run folder with one writer
# (src/lock.c): each point is run to its end exactly once, by one of the two; the other
# skips it ("being run by another process") or has its attempt refused (exit 5), and
# records nothing for it; while they run, `sweep status` names the writer from the lease;
# every point's final checkpoint equals a straight `dilato run` of its scene.
# Usage: test_lock_sweep.sh DILATO
set -u
. "$(dirname "$0")/lib.sh"
BIN=${1:?usage: test_lock_sweep.sh DILATO}
export HDF5_USE_FILE_LOCKING=FALSE DILATO_LEASE_BEAT=0.2
dl_tmpdir; T=$dl_tmp
cd "$T" || fail "cannot enter $T"
cat > tiny.cfg <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
grains = { count = 150; seed = 3; };
container = { width = 8.0; };
deposition = { drag = 3.0; settle_ke = 1e-3; relax_steps = 300; batch = 40; };
cycling = { amplitude = 5e-3; steps_per_cycle = 400; cycles = 16; };
output = { snapshot_every = 1; checkpoint_every = 2; checkpoint_minutes = 0; report_seconds = 100; };
CFG
cat > sweep.cfg <<'CFG'
base = "tiny.cfg";
vary = ( { key = "cycling.amplitude"; values = [1e-3, 3e-3, 5e-3]; } );
CFG
"$BIN" sweep expand sweep.cfg --out S > /dev/null || fail "expand exited $?"
"$BIN" sweep local sweep.cfg --out S -j 2 --threads 1 > one.out 2>&1 & p1=$!
"$BIN" sweep local sweep.cfg --out S -j 2 --threads 1 > two.out 2>&1 & p2=$!
# while they run: the status of a running point names its writer from the lease
seen=0; n=0
while kill -0 $p1 2>/dev/null || kill -0 $p2 2>/dev/null; do
  "$BIN" sweep status S 2> /dev/null | grep -q "running (pid [0-9]* on $(hostname), local sweep" && seen=1
  [ $seen -eq 1 ] && break
  sleep 0.1; n=$((n + 1)); [ $n -lt 600 ] || break
done
wait $p1; r1=$?
wait $p2; r2=$?
for r in $r1 $r2; do [ $r -eq 0 ] || [ $r -eq 5 ] || { cat one.out two.out >&2; fail "a sweep exited $r (expected 0 or 5)"; }; done
[ $seen -eq 1 ] || { "$BIN" sweep status S >&2; fail "sweep status never named a point's writer from its lease"; }
busy=$(cat one.out two.out | grep -c "being run by another process")
[ "$busy" -ge 1 ] || { cat one.out two.out >&2; fail "neither sweep met a point the other was running"; }
for p in p000 p001 p002; do
  d=$(grep -c "dilato: done:" S/points/$p/run.log)
  [ "$d" -eq 1 ] || { cat S/points/$p/run.log >&2; fail "$p ran to its end $d times, expected once"; }
  grep -q "^0 " S/points/$p/exit || fail "$p: exit record $(cat S/points/$p/exit)"
  ls S/points/$p | grep -q "\.old-" && fail "$p: a series was moved aside"
  [ -e S/points/$p/lease ] && fail "$p: lease left after its end"
  "$BIN" run S/points/$p/scene.cfg --out R$p --threads 1 --quiet || fail "straight run of $p exited $?"
  "$BIN" diff "$(ls R$p/restart/ckpt-*.h5 | tail -1)" "$(ls S/points/$p/restart/ckpt-*.h5 | tail -1)" > /dev/null ||
    fail "$p: final checkpoint differs from a straight run of its scene"
done
"$BIN" sweep status S > st.out || fail "status exited $?"
grep -q "3 points: 0 pending, 0 running, 0 stopped, 3 done, 0 failed" st.out || { cat st.out >&2; fail "status after both sweeps"; }
"$BIN" sweep local sweep.cfg --out S --threads 1 > three.out 2>&1 || fail "a third sweep exited $?"
grep -q "0 done now, 3 done before" three.out || { cat three.out >&2; fail "a third sweep reran points"; }
echo "two sweeps on one folder (exits $r1, $r2): every point ran once ($busy skips or refusals), each exact; ok"
