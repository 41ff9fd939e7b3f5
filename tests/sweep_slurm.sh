#!/bin/sh
# sweep_slurm.sh — a sweep as a job array on a real Slurm (single node on loopback:
# scripts/slurm-loopback.sh start). Submits 3 quick points with `dilato sweep slurm
# --submit`, sends one running task USR1 through its batch script (as Slurm does before
# the walltime, --signal=B:USR1@S), and checks: that task checkpoints, exits 75 and
# requeues itself, the requeued attempt resumes from its checkpoint, every point
# finishes, `sweep status` says done, and the requeued point's final checkpoint is
# bit-identical (`dilato diff`, exit 0) to an uninterrupted `dilato run` of its scene.
# Exit 77 (skipped) when no Slurm controller answers.
# Usage: sweep_slurm.sh PATH/TO/dilato [BINDIR]
set -u
. "$(dirname "$0")/lib.sh"
BIN=${1:?usage: sweep_slurm.sh DILATO}
if ! command -v sbatch > /dev/null 2>&1 || ! scontrol ping 2>/dev/null | grep -q UP; then
  dl_skip "no Slurm controller answers (run scripts/slurm-loopback.sh start as root)"
fi
case "$(sinfo -h -o %t 2>/dev/null | head -n 1)" in
  idle* | mix* | alloc*) ;;
  *) dl_skip "Slurm is up but has no usable node" ;;
esac
T0=$(date +%s)
dl_tmpdir; W=$dl_tmp
chmod 755 "$W"
JOB=""
# when the test fails: the job array's queue entry, cancelled, and each point's last log lines
slurm_failed() {
  [ "$dl_status" -ne 0 ] || return 0
  [ -n "$JOB" ] && { squeue -j "$JOB" >&2; scancel "$JOB" 2>/dev/null; }
  for f in "$W"/S/points/*/run.log; do echo "--- $f" >&2; tail -n 8 "$f" >&2; done
}
dl_cleanup=slurm_failed
cd "$W" || fail "cannot enter $W"
cat > tiny.cfg <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
grains = { count = 150; seed = 5; };
container = { width = 8.0; };
deposition = { drag = 3.0; settle_ke = 1e-3; relax_steps = 300; batch = 40; };
cycling = { amplitude = 5e-3; steps_per_cycle = 400; cycles = 60; };
output = { snapshot_every = 1; checkpoint_every = 2; checkpoint_minutes = 0; report_seconds = 100; };
CFG
cat > sweep.cfg <<'CFG'
base = "tiny.cfg";
vary = ( { key = "cycling.amplitude"; values = [2e-3, 5e-3, 8e-3]; } );
CFG
"$BIN" sweep slurm sweep.cfg --out S --time 10 --submit > submit.out 2>&1 || { cat submit.out; fail "sweep slurm --submit exited $?"; }
JOB=$(sed -n 's/^Submitted batch job \([0-9]*\).*/\1/p' submit.out)
[ -n "$JOB" ] || { cat submit.out; fail "no job id from sbatch"; }
grep -q "^#SBATCH --signal=B:USR1@120" S/sweep.sbatch && grep -q "^#SBATCH --requeue" S/sweep.sbatch &&
  grep -q "^#SBATCH --array=0-2" S/sweep.sbatch || fail "sweep.sbatch lacks --signal, --requeue or --array"
echo "submitted job array $JOB"
# the uninterrupted reference run of point p001, meanwhile, outside Slurm
"$BIN" run S/points/p001/scene.cfg --out ref --threads 1 --quiet > ref.log 2>&1 &
refpid=$!

# wait until task 1 runs and has cycled a little, then signal its batch script
i=0
until [ -f S/points/p001/running ] && ls S/points/p001/restart/ckpt-*.h5 > /dev/null 2>&1; do
  i=$((i + 1)); [ $i -gt 1200 ] && fail "task ${JOB}_1 did not start cycling within 120 s"
  sleep 0.1
done
[ -f S/points/p001/exit ] && fail "task ${JOB}_1 finished before it could be signalled"
scancel --signal=USR1 --batch "${JOB}_1" || fail "scancel --signal=USR1 --batch ${JOB}_1"
echo "sent USR1 to ${JOB}_1 at $(($(date +%s) - T0)) s"
i=0
until grep -q "requeueing" S/points/p001/run.log 2>/dev/null; do
  i=$((i + 1)); [ $i -gt 600 ] && fail "task ${JOB}_1 did not checkpoint and requeue within 60 s"
  sleep 0.1
done
grep -q "^75 " S/points/p001/exit || fail "the signalled attempt did not exit 75"
"$BIN" sweep status S | grep "^p001" | grep -q "stopped\|running" || fail "status of the requeued point"
scontrol update JobId="${JOB}_1" StartTime=now > /dev/null 2>&1 # do not wait for the requeue delay

# every point finishes
i=0
while :; do
  n=0
  for p in p000 p001 p002; do grep -q "^0 " S/points/$p/exit 2>/dev/null && n=$((n + 1)); done
  [ $n -eq 3 ] && break
  i=$((i + 1)); [ $i -gt 2400 ] && fail "only $n of 3 points finished within 240 s"
  sleep 0.1
done
echo "all points done at $(($(date +%s) - T0)) s"
grep -q "restart 1" S/points/p001/run.log || fail "p001: no second (requeued) attempt in run.log"
grep -q "resuming from" S/points/p001/run.log || fail "p001: the requeued attempt did not resume"
"$BIN" sweep status S > status.out
cat status.out
grep -q "3 points: 0 pending, 0 running, 0 stopped, 3 done, 0 failed" status.out || fail "sweep status"

wait $refpid || { cat ref.log; fail "reference run exited $?"; }
a=$(ls ref/restart/ckpt-*.h5 | tail -n 1)
b=$(ls S/points/p001/restart/ckpt-*.h5 | tail -n 1)
[ "$(basename "$a")" = "$(basename "$b")" ] || fail "final checkpoints $(basename "$a") vs $(basename "$b")"
"$BIN" diff "$a" "$b" > diff.out || { cat diff.out; fail "the requeued point differs from a straight run"; }
echo "ok: array of 3 under Slurm, ${JOB}_1 signalled, checkpointed, requeued, resumed; bit-identical ($(($(date +%s) - T0)) s)"
exit 0
