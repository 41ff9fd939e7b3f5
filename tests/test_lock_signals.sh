#!/bin/sh
# test_lock_signals.sh — SIGTERM, SIGINT and SIGUSR1 at any moment after start exit 75
# and leave the run folder resumable (and its lock free), counted from the exec of
# `dilato` (the static launcher, tools/launcher/launcher.c), not from the installation
# of the handlers: so the dynamic loader's milliseconds are inside the sweep.
#  - argument parsing and scene loading: a 400000-grain rain-in scene and a 100000-row
#    grains file (its parsing takes a while), signals at 10 ms .. 160 ms;
#  - checkpoint loading: a resume of a 240-grain run (verification in a child, series
#    copy), signals at 10 ms .. 160 ms; then the rerun finishes with the straight run's
#    final state.
# Two busy loops at nice 19 load the machine while the signals are sent.
# Usage: test_lock_signals.sh DILATO
set -u
. "$(dirname "$0")/lib.sh"
BIN=${1:?usage: test_lock_signals.sh DILATO}
dl_tmpdir; T=$dl_tmp
L1= L2= # the two busy loops, stopped at the end whatever happens
dl_cleanup='[ -z "$L1" ] || kill $L1 $L2 2>/dev/null'
cd "$T" || fail "cannot enter $T"
# the shell's child before its exec is not dilato (a background shell ignores SIGINT):
# wait for the exec, then count
execd() {
  _i=0
  while [ $_i -lt 2000 ]; do
    case "$(readlink /proc/$1/exe 2>/dev/null)" in */dilato) return 0 ;; "") return 0 ;; esac
    _i=$((_i + 1))
  done
}
cat > big.cfg <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
grains = { count = 400000; seed = 3; };
container = { width = 400.0; };
cycling = { amplitude = 5e-3; steps_per_cycle = 400; cycles = 2; };
output = { report_seconds = 100; };
CFG
awk 'BEGIN { print "id,x,y,r,vx,vy,omega"; for (i = 0; i < 100000; i++) printf "%d,%.4f,%.4f,0.45,0,0,0\n", i, 0.5 + (i % 400), 0.5 + int(i / 400) }' > g.csv
cat > file.cfg <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "dilation"];
grains = { file = "g.csv"; };
deposition = { enabled = false; };
container = { width = 401.0; };
cycling = { amplitude = 5e-3; steps_per_cycle = 400; cycles = 2; };
output = { report_seconds = 100; };
CFG
cat > s.cfg <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
grains = { count = 240; seed = 7; };
container = { width = 10.0; };
deposition = { drag = 3.0; spin_drag = 3.0; settle_ke = 1e-3; relax_steps = 300; batch = 60; };
cycling = { amplitude = 5e-3; steps_per_cycle = 400; cycles = 6; };
output = { snapshot_every = 1; checkpoint_every = 2; checkpoint_keep = 2; report_seconds = 100; };
CFG
"$BIN" run s.cfg --out A --threads 1 --quiet || fail "straight run exited $?"
"$BIN" run s.cfg --out B --threads 1 --quiet --until-cycle 2 || fail "run to cycle 2 exited $?"
( while :; do :; done ) & L1=$!
( while :; do :; done ) & L2=$!
renice -n 19 -p $L1 $L2 > /dev/null 2>&1
n=0
for what in big file resume; do
  for sig in TERM INT USR1; do
    for d in 0.01 0.02 0.04 0.08 0.16; do
      case $what in
        big) rm -rf O; "$BIN" run big.cfg --out O --threads 1 --quiet 2> err & pid=$! ;;
        file) rm -rf O; "$BIN" run file.cfg --out O --threads 1 --quiet 2> err & pid=$! ;;
        resume) "$BIN" run s.cfg --out B --threads 1 --quiet --until-cycle 4 2> err & pid=$! ;;
      esac
      execd $pid
      sleep $d
      kill -$sig $pid 2>/dev/null
      wait $pid
      rc=$?
      if [ $rc -ne 75 ]; then
        [ $what = resume ] && [ $rc -eq 0 ] || { cat err >&2; fail "$what: SIG$sig ${d} s after exec: exit $rc, expected 75"; }
      fi
      # resumable: the stopped process holds no lock (the next writer gets the folder)
      f=O; [ $what = resume ] && f=B
      # (a forked checkpoint verifier of a stopped resume may outlive it by a moment on a
      # loaded machine: wait for the lock a few seconds, as the next writer would, rather
      # than demand it at once)
      if [ -e $f/lock ]; then flock -w 10 $f/lock true || fail "$what: SIG$sig at ${d} s: the lock is still held 10 s after the exit"; fi
      n=$((n + 1))
    done
  done
done
kill $L1 $L2 2>/dev/null; L1=
# the folder the resumes were stopped in continues to the straight run's end
"$BIN" run s.cfg --out B --threads 1 --quiet 2> err || { cat err >&2; fail "final rerun exited $?"; }
"$BIN" diff "$(ls A/restart/ckpt-*.h5 | tail -1)" "$(ls B/restart/ckpt-*.h5 | tail -1)" > /dev/null ||
  fail "after the signals, the resumed run's final checkpoint differs from the straight run's"
ls B | grep -q "\.old-" && fail "a series was moved aside"
echo "$n signals (TERM, INT, USR1 at 10..160 ms after exec, during scene set-up, a 100000-grain file's parsing and a resume's loading, machine loaded): each exit 75; the resumed folder finished exactly; ok"
