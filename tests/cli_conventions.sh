#!/bin/sh
# cli_conventions.sh DILATO COMPACTION WORK — the command-line conventions and watching a
# running run (README.md, docs/series.md "Watching a running run"):
#   --version (with the kernels' instruction set), `dilato help CMD` = `dilato CMD --help`,
#   an unknown `help` topic is a usage error;
#   a run reports an ETA during the rain-in;
#   while a run goes on, `dilato status DIR` says running, with stage, cycle, φ, rate,
#   ETA and the checkpoint; `dilato export` and an analysis tool read its series (from the
#   copy at the last checkpoint); export's frame ranges and refusals; after SIGTERM,
#   status says stopped.
. "$(dirname "$0")/lib.sh"
dilato=$1 compaction=$2 work=$3
pid= # the running run, stopped if the test fails while it runs
dl_cleanup='[ -z "$pid" ] || kill "$pid" 2>/dev/null'
dl_workdir "$work"

"$dilato" --version > v.txt || fail "--version"
grep -q "^dilato [0-9]" v.txt && grep -q "^kernels: " v.txt || fail "--version output: $(cat v.txt)"
for c in run resume inspect diff check sweep status export mobilisation movie; do
  "$dilato" help $c > h1.txt || fail "dilato help $c exits $?"
  "$dilato" $c --help > h2.txt || fail "dilato $c --help"
  cmp -s h1.txt h2.txt || fail "dilato help $c differs from dilato $c --help"
  grep -q "usage: dilato $c" h1.txt || fail "dilato help $c does not show its usage"
done
"$dilato" help nosuch > /dev/null 2> e.txt; [ $? -eq 2 ] || fail "help of an unknown command: exit 2"
grep -q "unknown command 'nosuch'" e.txt || fail "help nosuch message: $(cat e.txt)"
echo "cli_conventions.sh: --version and help CMD ok"

cat > long.cfg <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
gravity = 9.81;
grains = { count = 400; seed = 2; };
container = { width = 10.0; };
deposition = { batch = 40; settle_ke = 1e-3; relax_steps = 500; max_steps = 2000000; };
cycling = { amplitude = 5e-3; steps_per_cycle = 2000; cycles = 400; };
output = { snapshot_every = 1; checkpoint_every = 2; report_seconds = 0.05; };
CFG
"$dilato" run long.cfg --out run --threads 1 2> run.log &
pid=$!
# wait (at most 120 s) for the cycles and a second checkpoint with its series copy
i=0
until grep -q "^stage = cycle" run/status.txt 2>/dev/null && [ -e run/restart/series-backup.h5 ] &&
      [ "$(ls run/restart/ckpt-*.h5 2>/dev/null | wc -l)" -ge 2 ]; do
  i=$((i + 1)); [ $i -le 600 ] || fail "the run did not reach its second checkpoint in 120 s"
  kill -0 $pid 2>/dev/null || fail "the run ended early: $(tail -3 run.log)"
  sleep 0.2
done
grep -q "ETA rain-in [0-9][0-9]:[0-9][0-9]:[0-9][0-9]" run.log || fail "no ETA during the rain-in: $(grep deposit run.log | tail -2)"
echo "cli_conventions.sh: rain-in ETA: $(grep -o 'ETA rain-in [0-9:]*' run.log | head -1)"
"$dilato" status run > st.txt || fail "dilato status exits $?"
cat st.txt
grep -q "state: *running (pid $pid" st.txt || fail "status: not running"
grep -q "stage: *cycle" st.txt || fail "status: stage"
grep -q "cycle: *[0-9]*/400" st.txt || fail "status: cycle"
grep -q "phi: *0\.[0-9]" st.txt || fail "status: phi"
grep -q "ETA: *[0-9][0-9]:[0-9][0-9]:[0-9][0-9] (cycles)" st.txt || fail "status: ETA"
grep -q "checkpoint: run/restart/ckpt-" st.txt || fail "status: checkpoint"
# the running series is read from its copy at the last checkpoint
"$dilato" export run/series.h5 --format xyz --out running.xyz 2> ex.txt || fail "export of a running series: $(cat ex.txt)"
grep -q "reading the run's copy run/restart/series-backup.h5" ex.txt || fail "export: $(cat ex.txt)"
[ "$(head -1 running.xyz)" = 400 ] || fail "export: grain count"
ln -sf run/series.h5 link.h5   # a link to a running run's series finds the run's copy too
"$dilato" export link.h5 --format xyz --out link.xyz 2> ex.txt || fail "export through a link to a running series: $(cat ex.txt)"
grep -q "reading the run's copy" ex.txt && [ "$(head -1 link.xyz)" = 400 ] || fail "export through a link: $(cat ex.txt)"
"$dilato" export run/series.h5 --format lammps --frames -1: --out last.lammpstrj 2> /dev/null ||
  fail "export --frames -1:"
[ "$(grep -c '^ITEM: TIMESTEP' last.lammpstrj)" = 1 ] || fail "export --frames -1: wrote not one frame"
"$dilato" export run/series.h5 --format pdb --out x 2> e.txt; [ $? -eq 2 ] || fail "export --format pdb: exit 2"
grep -q "must be lammps, xyz or h5md3" e.txt || fail "export --format pdb: $(cat e.txt)"
"$dilato" export run/series.h5 --format xyz --frames 1:x --out x 2> /dev/null; [ $? -eq 2 ] || fail "export --frames 1:x: exit 2"
"$dilato" export missing.h5 --format xyz --out x 2> e.txt; [ $? -eq 1 ] || fail "export of a missing file: exit 1"
"$compaction" --out an run/series.h5 > an.txt 2>&1 || fail "dilato-compaction on a running series: $(tail -3 an.txt)"
ls an/*.tsv > /dev/null 2>&1 || fail "dilato-compaction wrote no table"
kill -TERM $pid
wait $pid
rc=$?
pid=
[ $rc -eq 75 ] || fail "SIGTERM: exit $rc, expected 75"
"$dilato" status run > st2.txt || fail "status after stop"
grep -q "state: *stopped (pid" st2.txt || fail "status after SIGTERM: $(head -2 st2.txt)"
# a folder without status.txt is described from its checkpoint
rm run/status.txt
"$dilato" status run > st3.txt || fail "status without status.txt"
grep -q "stage: *cycle, step" st3.txt || fail "status from the checkpoint: $(cat st3.txt)"
"$dilato" status nowhere > /dev/null 2>&1; [ $? -eq 1 ] || fail "status of an empty folder: exit 1"
echo "cli_conventions.sh: ok"
