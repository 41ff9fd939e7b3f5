#!/bin/sh
# sweep_plan.sh — `dilato sweep plan` on two tiny sweeps (150 grains, width 8, 400 steps a
# cycle): two depositions, and two branches, each from one of them (grains.from).
#  - refused before anything runs, naming the plan file and the field: a missing sweep
#    file, a dependency cycle, an unknown key, a plan without a pinned build, two entries
#    of one folder without point lists, two of one name, an `after` naming no entry, a
#    point the sweep does not have, a branch of a sweep its entry does not wait for;
#  - `plan pin` copies the build beside the plan and names it in the plan;
#  - `plan run -j 2`: a branch never starts before the deposition it branches from is
#    done, and the first branch starts while the other deposition still runs (the wait
#    is per point); SIGTERM mid-plan: every running point checkpoints, exit 75; the same
#    command continues to exit 0; every point's final checkpoint equals (`dilato diff`) a
#    straight `dilato run` of its scene;
#  - `plan status`: per sweep, states and work left, while running and at the end;
#  - two `plan run` on one folder at once: both exit 0, every point runs to its end once;
#  - a changed pinned program, and a folder run with another build, are refused.
# Usage: sweep_plan.sh DILATO
set -u
. "$(dirname "$0")/lib.sh"
BIN=${1:?usage: sweep_plan.sh DILATO}
export HDF5_USE_FILE_LOCKING=FALSE DILATO_LEASE_BEAT=0.2
dl_tmpdir; W=$dl_tmp
cd "$W" || fail "cannot enter $W"

# a plan folder: the scenes, the sweeps and the plan; the branches name the depositions
# of the folder the plan runs in (CAMP, beside it) relative to their base scene
mkplan() { # mkplan FOLDER CAMP
  mkdir -p "$1"
  cat > "$1/dep.cfg" <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
grains = { count = 150; seed = 3; };
container = { width = 8.0; };
deposition = { drag = 3.0; settle_ke = 1e-3; relax_steps = 300; batch = 40; };
cycling = { amplitude = 5e-3; steps_per_cycle = 400; cycles = 2; };
output = { snapshot_every = 1; checkpoint_every = 1; checkpoint_minutes = 0; report_seconds = 0.2; };
CFG
  cat > "$1/branch.cfg" <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "dilation"];
container = { width = 8.0; };
cycling = { amplitude = 3e-3; steps_per_cycle = 400; cycles = 24; };
output = { snapshot_every = 1; checkpoint_every = 2; checkpoint_minutes = 0; report_seconds = 0.2; };
CFG
  cat > "$1/dep.sweep" <<'CFG'
base = "dep.cfg";
mode = "zip";
vary = ( { key = "grains.seed"; values = [3, 4]; }, { key = "cycling.cycles"; values = [2, 4]; } );
CFG
  cat > "$1/branch.sweep" <<CFG
base = "branch.cfg";
mode = "zip";
vary = ( { key = "grains.from"; values = ["../$2/runs/dep/points/p000", "../$2/runs/dep/points/p001"]; },
         { key = "cycling.amplitude"; values = [1e-3, 3e-3]; } );
CFG
  cat > "$1/plan.cfg" <<'CFG'
# two depositions, then the branches of each
jobs = 2;
sweeps = (
  { sweep = "dep.sweep"; },
  { sweep = "branch.sweep"; after = ["dep"]; }
);
CFG
}
mkplan P camp

# ---- refused before anything runs
"$BIN" sweep plan run P/plan.cfg --out camp > nobuild.out 2>&1 && fail "a plan without a pinned build ran"
grep -q "P/plan.cfg: the plan pins no build .*dilato sweep plan pin P/plan.cfg" nobuild.out ||
  fail "no-build message: $(cat nobuild.out)"
[ -e camp/runs ] && fail "files written for a plan without a pinned build"
sed 's/"branch.sweep"/"nope.sweep"/' P/plan.cfg > P/missing.cfg
"$BIN" sweep plan run P/missing.cfg --out X > missing.out 2>&1 && fail "a missing sweep file was accepted"
grep -q 'P/missing.cfg:5: sweeps\[1\].sweep = "nope.sweep": cannot read .*nope.sweep: No such file' missing.out ||
  fail "missing-sweep message: $(cat missing.out)"
cat > P/cycle.cfg <<'CFG'
sweeps = (
  { sweep = "dep.sweep"; after = ["branch"]; },
  { sweep = "branch.sweep"; after = ["dep"]; }
);
CFG
"$BIN" sweep plan status P/cycle.cfg --out X > cycle.out 2>&1 && fail "a dependency cycle was accepted"
grep -q 'P/cycle.cfg:2: sweeps\[0\].after: a dependency cycle: dep -> branch -> dep' cycle.out ||
  fail "cycle message: $(cat cycle.out)"
printf 'sweeps = ( { sweep = "dep.sweep"; priority = 2; } );\n' > P/unknown.cfg
"$BIN" sweep plan run P/unknown.cfg --out X > unknown.out 2>&1 && fail "an unknown key was accepted"
grep -q 'P/unknown.cfg:1: sweeps\[0\].priority: unknown key' unknown.out || fail "unknown-key message: $(cat unknown.out)"
cat > P/shared.cfg <<'CFG'
sweeps = (
  { name = "a"; sweep = "dep.sweep"; points = ["p000"]; },
  { name = "b"; sweep = "dep.sweep"; },
  { name = "a"; sweep = "branch.sweep"; after = ["nobody"]; }
);
CFG
"$BIN" sweep plan status P/shared.cfg --out X > shared.out 2>&1 && fail "two entries of one folder, one without points, accepted"
grep -q 'P/shared.cfg:3: sweeps\[1\]: "runs/dep" is also the folder of sweeps\[0\] (a): entries that share a sweep need a `points` list each' shared.out ||
  fail "shared-folder message: $(cat shared.out)"
sed -i '3d' P/shared.cfg
"$BIN" sweep plan status P/shared.cfg --out X > dup.out 2>&1 && fail "two entries of one name accepted"
grep -q 'P/shared.cfg:3: sweeps\[1\].name: "a" is already the name of sweeps\[0\]' dup.out || fail "duplicate-name message: $(cat dup.out)"
sed -i 's/name = "a"; sweep = "branch/name = "c"; sweep = "branch/' P/shared.cfg
"$BIN" sweep plan status P/shared.cfg --out X > nobody.out 2>&1 && fail "an after naming no entry accepted"
grep -q 'P/shared.cfg:3: sweeps\[1\].after: "nobody" is not the name of an entry of the plan' nobody.out ||
  fail "unknown-after message: $(cat nobody.out)"
[ -e X ] && fail "files written for a refused plan"

# ---- the pin: a copy of this build beside the plan, named in the plan
"$BIN" sweep plan pin P/plan.cfg > pin.out 2>&1 || fail "plan pin exited $?: $(cat pin.out)"
build=$(sed -n 's/^build = "\(.*\)";$/\1/p' P/plan.cfg)
[ -n "$build" ] && [ -x "P/$build/dilato" ] && [ -s "P/$build/PIN" ] || fail "no pinned build named in the plan: $(cat pin.out)"
grep -q "^version = $("$BIN" --version | head -n 1)$" "P/$build/PIN" || fail "PIN does not record this build's version"
"$BIN" sweep plan pin P/plan.cfg > pin2.out 2>&1 || fail "a second pin exited $?"
grep -q "pinned already" pin2.out || fail "second pin: $(cat pin2.out)"

# a branch of a sweep its entry does not wait for: refused once the points are known
sed 's/ after = \["dep"\];//' P/plan.cfg > P/noafter.cfg
"$BIN" sweep plan run P/noafter.cfg --out camp > noafter.out 2>&1 && fail "a branch without its after was run"
grep -q 'P/noafter.cfg:5: sweeps\[1\] (branch): point branch/p000 branches from dep/p000, a point of sweeps\[0\] (dep), which it does not wait for: add "dep" to sweeps\[1\].after' noafter.out ||
  fail "no-after message: $(cat noafter.out)"
ls camp/runs/*/points/*/run.log > /dev/null 2>&1 && fail "a point ran for a refused plan"
sed 's/{ sweep = "dep.sweep"; }/{ sweep = "dep.sweep"; points = ["p000", "p007"]; }/' P/plan.cfg > P/nopoint.cfg
"$BIN" sweep plan run P/nopoint.cfg --out camp > nopoint.out 2>&1 && fail "a point the sweep lacks was accepted"
grep -q 'P/nopoint.cfg:4: sweeps\[0\].points: "p007" is not a point of runs/dep (2 points: p000 … p001)' nopoint.out ||
  fail "unknown-point message: $(cat nopoint.out)"
ls camp/runs/*/points/*/run.log > /dev/null 2>&1 && fail "a point ran for a refused plan"

# ---- run, stop mid-plan, continue
"$BIN" sweep plan run P/plan.cfg --out camp -j 2 > run1.out 2>&1 &
pid=$!
i=0
until ls camp/runs/branch/points/p00*/restart/ckpt-*.h5 > /dev/null 2>&1; do
  i=$((i + 1)); [ $i -lt 400 ] || { kill -TERM $pid; fail "no branch checkpoint within 40 s: $(cat run1.out)"; }
  kill -0 $pid 2>/dev/null || fail "plan run ended before a branch checkpointed: $(cat run1.out)"
  sleep 0.1
done
"$BIN" sweep plan status P/plan.cfg --out camp > status1.out 2>&1 || fail "plan status exited $?"
# (the count is of a scan, not of one instant: a point that ends while the scan runs and
# the one the runner starts next can both be seen running, "3 running" with -j 2)
grep -q "^branch  runs/branch .* [1-9][0-9.e+]*  " status1.out && grep -q "[1-9] running" status1.out ||
  { cat status1.out; fail "status while running: no running branch with work left"; }
kill -TERM $pid
wait $pid
rc=$?
[ $rc -eq 75 ] || fail "plan run after SIGTERM exited $rc, expected 75: $(cat run1.out)"
grep -q "^branch/p00[01]: stopped with a checkpoint (exit 75" run1.out || fail "no branch stopped with a checkpoint: $(cat run1.out)"
"$BIN" sweep plan status P/plan.cfg --out camp > status2.out 2>&1
grep -q "[1-4] stopped" status2.out || { cat status2.out; fail "status after the stop: nothing stopped"; }
"$BIN" sweep plan run P/plan.cfg --out camp -j 2 > run2.out 2>&1 || fail "the rerun exited $?: $(cat run2.out)"
grep -q "resuming from" camp/runs/branch/points/p000/run.log || grep -q "resuming from" camp/runs/branch/points/p001/run.log ||
  fail "no branch resumed from its checkpoint"
# the order: a branch starts only after its deposition is done; the first branch starts
# while the other deposition still runs (its end comes later in the same output)
cat run1.out run2.out > both.out
for p in p000 p001; do
  d=$(grep -n "^dep/$p: done" both.out | head -n 1 | cut -d: -f1)
  b=$(grep -n "^branch/$p: started" both.out | head -n 1 | cut -d: -f1)
  [ -n "$d" ] && [ -n "$b" ] && [ "$b" -gt "$d" ] || fail "branch/$p started (line $b) before dep/$p was done (line $d): $(cat both.out)"
done
first=$(grep -m 1 "^branch/p00[01]: started" run1.out | sed 's|^branch/\(p00[01]\).*|\1|')
other=p000; [ "$first" = p000 ] && other=p001
b=$(grep -n "^branch/$first: started" run1.out | head -n 1 | cut -d: -f1)
d=$(grep -n "^dep/$other: \(done\|stopped\)" run1.out | head -n 1 | cut -d: -f1)
[ -n "$d" ] && [ "$b" -lt "$d" ] || fail "branch/$first waited for dep/$other too (per-sweep, not per-point): $(cat run1.out)"
# every point equals a straight run of its scene
for s in dep branch; do
  for p in p000 p001; do
    pd=camp/runs/$s/points/$p
    grep -q "^0 " $pd/exit || fail "$s/$p: exit record $(cat $pd/exit)"
    "$BIN" run $pd/scene.cfg --out R-$s-$p --threads 1 --quiet || fail "straight run of $s/$p exited $?"
    a=$(ls R-$s-$p/restart/ckpt-*.h5 | tail -n 1); c=$(ls $pd/restart/ckpt-*.h5 | tail -n 1)
    [ "$(basename "$a")" = "$(basename "$c")" ] || fail "$s/$p: final checkpoints $(basename "$a") vs $(basename "$c")"
    "$BIN" diff "$a" "$c" > diff.out || fail "$s/$p differs from a straight run: $(cat diff.out)"
  done
done
"$BIN" sweep plan status P/plan.cfg --out camp > status3.out 2>&1 || fail "final status exited $?"
grep -q "^dep     runs/dep          2        0        0        0     2       0               0  -$" status3.out &&
  grep -q "^branch  runs/branch       2        0        0        0     2       0               0  -$" status3.out &&
  grep -q "^4 points: 0 pending, 0 running, 0 stopped, 4 done, 0 failed; nothing left to run$" status3.out ||
  { cat status3.out; fail "final status"; }
"$BIN" sweep plan run P/plan.cfg --out camp > run3.out 2>&1 || fail "a third run exited $?"
grep -q "0 done now, 4 done before" run3.out || fail "a third run reran points: $(cat run3.out)"

# ---- two runners on one folder: each point runs once
mkplan Q camp2
"$BIN" sweep plan pin Q/plan.cfg > /dev/null 2>&1 || fail "pin of the second plan"
"$BIN" sweep plan run Q/plan.cfg --out camp2 -j 2 > one.out 2>&1 & p1=$!
"$BIN" sweep plan run Q/plan.cfg --out camp2 -j 2 > two.out 2>&1 & p2=$!
wait $p1; r1=$?
wait $p2; r2=$?
[ $r1 -eq 0 ] && [ $r2 -eq 0 ] || fail "two runners exited $r1 and $r2: $(cat one.out two.out)"
grep -q "being run by another process\|done by another runner" one.out two.out || fail "the runners never met: $(cat one.out two.out)"
for s in dep branch; do
  for p in p000 p001; do
    n=$(grep -c "dilato: done:" camp2/runs/$s/points/$p/run.log)
    [ "$n" -eq 1 ] || fail "$s/$p ran to its end $n times, expected once"
    grep -q "^0 " camp2/runs/$s/points/$p/exit || fail "$s/$p: exit record $(cat camp2/runs/$s/points/$p/exit)"
  done
done
a=$(ls camp2/runs/branch/points/p001/restart/ckpt-*.h5 | tail -n 1); c=$(ls R-branch-p001/restart/ckpt-*.h5 | tail -n 1)
"$BIN" diff "$a" "$c" > diff2.out || fail "a branch run by two runners differs from a straight run: $(cat diff2.out)"

# ---- the pin holds: a changed program, or another build over a folder, is refused
mkdir F F/libexec && cp "P/$build/dilato" F/dilato && cp "P/$build/libexec/dilato" F/libexec/dilato &&
  printf 'x' >> F/libexec/dilato || fail "cannot make a second build"
mkplan O camp
"$BIN" sweep plan pin O/plan.cfg --from F > pin3.out 2>&1 || fail "pin --from: $(cat pin3.out)"
"$BIN" sweep plan run O/plan.cfg --out camp > other.out 2>&1 && fail "a folder ran with another build"
grep -q "camp/build.pin: .*camp was run with .*a campaign's build never changes under it" other.out || fail "other-build message: $(cat other.out)"
chmod u+w "P/$build/libexec/dilato" && printf 'x' >> "P/$build/libexec/dilato"
"$BIN" sweep plan run P/plan.cfg --out camp > changed.out 2>&1 && fail "a changed pinned program ran"
grep -q "P/plan.cfg:[0-9]*: build: .*libexec/dilato: [0-9]* bytes, CRC-32 .* the pinned build has changed" changed.out ||
  fail "changed-build message: $(cat changed.out)"
"$BIN" sweep --help | grep -q "dilato sweep plan run PLAN.cfg --out DIR" || fail "sweep --help lacks plan run"
echo "ok: refusals, pin, plan run stopped and continued (per-point waits, each point exact), status, two runners, pin checks"
exit 0
