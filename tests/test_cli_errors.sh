#!/bin/sh
# test_cli_errors.sh — the `dilato` program on bad input and on runs that go wrong.
#
# Bad command lines (unknown option, unknown command, missing argument) exit 2 with the
# usage; a missing scene, checkpoint or CSV exits 1 naming the path; an output folder that
# cannot be created or written exits 1; a dt past the stability limit and two grains at the
# same centre are refused before anything runs. Runs provoked to go wrong — an infinite
# position (k_n = 5e307), a grain escaping through a wall, an overlap beyond the engine's
# limit after three good cycles — exit 3 with a message naming step, cycle, grain(s) and
# quantity, write restart/postmortem-STEP.h5 beside the checkpoints and leave every good
# checkpoint bit-identical. A full disk (a 300 KiB tmpfs; skipped when mount is not
# permitted) exits 1 with a clear message and keeps the last checkpoint and the series valid.
# Usage: sh test_cli_errors.sh [DILATO]   (default: $DILATO_BIN)
set -u
. "$(dirname "$0")/lib.sh"
B=${1:-${DILATO_BIN:?set DILATO_BIN or pass the dilato binary}}
S=${DILATO_SOURCE_DIR:-$(cd "$(dirname "$0")/.." && pwd)}
dl_tmpdir; T=$dl_tmp
MNT="" # the tmpfs mounted now, unmounted at the end whatever happens
dl_cleanup='[ -z "$MNT" ] || umount "$MNT" 2>/dev/null'
# every check runs and is counted; the test fails at the end if one did not hold
nbad=0; pass=0
ok() { pass=$((pass + 1)); }
bad() { nbad=$((nbad + 1)); echo "$dl_name: FAIL: $*" >&2; }
# expect STATUS PATTERN -- command...   (PATTERN: a fixed string that stderr must contain)
expect() {
  want=$1; pat=$2; shift 3
  "$@" >"$T/out" 2>"$T/err"; got=$?
  if [ "$got" -ne "$want" ]; then bad "$* -> status $got, want $want; stderr: $(head -c 600 "$T/err")"; return; fi
  if [ -n "$pat" ] && ! grep -qF -- "$pat" "$T/err"; then bad "$*: stderr lacks '$pat': $(head -c 600 "$T/err")"; return; fi
  ok
}
sum() { sha256sum "$@" | awk '{print $1}' | tr '\n' ' '; }

# ---- command line
expect 2 "unknown or incomplete option '--bogus'" -- "$B" run --bogus "$S/examples/quick/quick.cfg"
expect 2 "unknown or incomplete option" -- "$B" resume --until-cycle
expect 2 "expected exactly one SCENE.cfg" -- "$B" run
expect 2 "--threads 0" -- "$B" run --threads 0 "$S/examples/quick/quick.cfg"
expect 2 "--until-cycle x" -- "$B" run --until-cycle x "$S/examples/quick/quick.cfg"
"$B" frobnicate >/dev/null 2>"$T/err"; st=$?
if [ $st -ne 0 ] && grep -qF "unknown command 'frobnicate'" "$T/err"; then ok; else bad "unknown command: status $st"; fi

# ---- missing files
expect 1 "$T/nope.cfg" -- "$B" run "$T/nope.cfg" --out "$T/o0"
expect 1 "$T/nope.cfg" -- "$B" check "$T/nope.cfg"
expect 1 "$T/nope.h5" -- "$B" resume "$T/nope.h5"
"$B" inspect "$T/nope.h5" >/dev/null 2>"$T/err"; st=$?
if [ $st -ne 0 ] && grep -qF "$T/nope.h5" "$T/err"; then ok; else bad "inspect missing: status $st"; fi
[ ! -e "$T/o0" ] && ok || bad "a refused scene created its output folder"

# ---- scenes for the runs (explicit grains: no deposition, fast)
cat > "$T/rest.csv" <<'CSV'
id,x,y,r,vx,vy,omega
0,1.5,0.5,0.5,0,0,0
1,2.5,0.5,0.5,0,0,0
2,2.0,1.366,0.5,0,0,0
CSV
scene() { # NAME CSV KN EFFECTS EXTRA
  cat > "$T/$1.cfg" <<CFG
effects = [$4];
grains = { file = "$2"; };
container = { width = 5; };
contact = { kn = $3; eta = 1; };
deposition = { enabled = false; relax_steps = 0; };
cycling = { steps_per_cycle = 500; cycles = 10; };
output = { checkpoint_every = 1; report_seconds = 0; $5 };
CFG
}
scene rest rest.csv 1e3 '"gravity", "normal_damping", "dilation"' ""

# ---- output folder that cannot be created / written
: > "$T/afile"
expect 1 "cannot create output folder" -- "$B" run "$T/rest.cfg" --out "$T/afile/sub" --quiet
if mkdir -p "$T/ro" && mount -t tmpfs -o ro,size=64k tmpfs "$T/ro" 2>/dev/null; then
  MNT="$T/ro"
  expect 1 "cannot create output folder" -- "$B" run "$T/rest.cfg" --out "$T/ro/out" --quiet
  umount "$T/ro"; MNT=""
else
  echo "skip: read-only tmpfs (mount not permitted)"
fi

# ---- refused before running: dt past the limit, same centre
lim=$("$B" check "$T/rest.cfg" | sed -n 's/.*limit \([0-9.e+-]*\)).*/\1/p')
[ -n "$lim" ] && ok || bad "dilato check does not print the dt limit"
sed "s/^contact = .*/contact = { kn = 1e3; eta = 1; };\nintegration = { dt = 0.05; };/" "$T/rest.cfg" > "$T/dt.cfg"
expect 1 "must be < the stability limit $lim" -- "$B" check "$T/dt.cfg"
expect 1 "must be < the stability limit $lim" -- "$B" run "$T/dt.cfg" --out "$T/o_dt" --quiet
[ ! -e "$T/o_dt" ] && ok || bad "a dt past the limit created output"
expect 1 "same position as the grain at line" -- "$B" check "$S/tests/scenes/bad/csv_same_pos.cfg"

# ---- runs that go wrong: exit 3, message, post-mortem beside the good checkpoints
printf 'id,x,y,r,vx,vy,omega\n0,2.0,0.5,0.5,0,0,0\n1,2.99,0.5,0.5,0,0,0\n' > "$T/nan.csv"
scene nan nan.csv 5e307 '"gravity"' ""
expect 3 "step 1, cycle 0: grain 0: x = -inf is not finite" -- "$B" run "$T/nan.cfg" --out "$T/o_nan" --quiet
ls "$T"/o_nan/restart/postmortem-000000000001.h5 >/dev/null 2>&1 && ok || bad "no post-mortem for the NaN run"
"$B" inspect "$T/o_nan/restart/postmortem-000000000001.h5" > "$T/insp" 2>&1 && grep -q "checksums: *ok" "$T/insp" && ok || bad "post-mortem of the NaN run does not verify"

printf 'id,x,y,r,vx,vy,omega\n0,2.5,0.5,0.5,0,0,0\n1,1.5,0.5,0.5,-1e5,0,0\n' > "$T/esc.csv"
scene esc esc.csv 1e3 '"gravity", "dilation"' ""
expect 3 "step 1, cycle 0: grain 1 escaped the container at (" -- "$B" run "$T/esc.cfg" --out "$T/o_esc" --quiet
ls "$T"/o_esc/restart/postmortem-*.h5 >/dev/null 2>&1 && ok || bad "no post-mortem for the escape"

# a grain thrown up lands on another after 3 good cycles: overlap beyond 0.25 d in cycle 4
printf 'id,x,y,r,vx,vy,omega\n0,2.5,0.5,0.5,0,0,0\n1,2.5,1.5,0.5,0,15,0\n' > "$T/fly.csv"
scene fly fly.csv 1e3 '"gravity", "dilation"' "checkpoint_keep = 5;"
expect 0 "" -- "$B" run "$T/fly.cfg" --out "$T/o_fly" --until-cycle 3 --quiet
good=$(ls "$T"/o_fly/restart/ckpt-*.h5 2>/dev/null)
before=$(sum $good)
[ -n "$good" ] && ok || bad "no checkpoint after 3 cycles"
expect 3 "step 2190, cycle 4: grains 0 and 1 overlap by 0.2528 d (limit 0.25 d)" -- "$B" run "$T/fly.cfg" --out "$T/o_fly"
grep -qF "resuming from" "$T/err" && ok || bad "the failing run did not resume from the good checkpoint"
[ "$(sum $good)" = "$before" ] && ok || bad "a good checkpoint changed after the failure"
[ -f "$T/o_fly/restart/postmortem-000000002190.h5" ] && ok || bad "no postmortem-000000002190.h5: $(ls "$T/o_fly/restart")"
for f in $good; do [ -f "$f" ] && ok || bad "good checkpoint $f was removed"; done
for f in $good "$T/o_fly/restart/postmortem-000000002190.h5"; do
  "$B" inspect "$f" > "$T/insp" 2>&1 && grep -q "checksums: *ok" "$T/insp" && ok || bad "$f does not verify"
done
# rerunning fails the same way, from the same good checkpoint (deterministic evidence)
expect 3 "step 2190, cycle 4: grains 0 and 1 overlap by 0.2528 d" -- "$B" run "$T/fly.cfg" --out "$T/o_fly" --quiet
grep -qF "closing at" "$T/err" && grep -qF ": an impact" "$T/err" && ok || bad "the thrown grain's overlap is not called an impact: $(cat "$T/err")"
# an overlap reached by a slow creep under a weight the contact law is too soft for: the
# message says static overload (k_n = 10, overdamped: two stacked grains sink at 0.1 d/t)
printf 'id,x,y,r,vx,vy,omega\n0,2.5,0.5,0.5,0,0,0\n1,2.5,1.5,0.5,0,0,0\n' > "$T/creep.csv"
scene creep creep.csv 10 '"gravity", "normal_damping", "dilation"' ""
sed -i 's/eta = 1; };/eta = 1000; }; integration = { dt = 1e-3; };/; s/cycles = 10;/cycles = 60;/' "$T/creep.cfg"
expect 3 "overlaps the floor by 0.2501 d (limit 0.25 d); elastic force 0.51 m g, closing at 0.0999 d per unit time: nearly at rest against each other: a static overload, k_n too soft" -- "$B" run "$T/creep.cfg" --out "$T/o_creep" --quiet
[ "$(sum $good)" = "$before" ] && ok || bad "a good checkpoint changed after the second failure"

# ---- full disk: 300 KiB tmpfs
if mkdir -p "$T/full" && mount -t tmpfs -o size=300k tmpfs "$T/full" 2>/dev/null; then
  MNT="$T/full"
  sed 's/checkpoint_every = 1;/checkpoint_every = 1; checkpoint_keep = 2;/; s/cycles = 10;/cycles = 400;/; s/steps_per_cycle = 500;/steps_per_cycle = 100;/' "$T/rest.cfg" > "$T/full.cfg"
  expect 6 "nothing is lost: the last good checkpoint is $T/full/o/restart/ckpt-" -- "$B" run "$T/full.cfg" --out "$T/full/o" --quiet
  last=$(ls "$T"/full/o/restart/ckpt-*.h5 2>/dev/null | tail -1)
  if [ -n "$last" ] && "$B" inspect "$last" > "$T/insp" 2>&1 && grep -q "checksums: *ok" "$T/insp"; then ok; else bad "no valid checkpoint left on the full disk"; fi
  ls "$T"/full/o/restart/*.tmp >/dev/null 2>&1 && bad "a .tmp file was left on the full disk" || ok
  # the series stays readable: the run resumes from the last checkpoint on a roomier disk
  cp -r "$T/full/o" "$T/roomy"
  umount "$T/full"; MNT=""
  sed 's/cycles = 400;/cycles = 5;/' "$T/full.cfg" > "$T/full5.cfg"
  expect 0 "resuming from" -- "$B" run "$T/full5.cfg" --out "$T/roomy"
else
  echo "skip: full-disk test (mount not permitted)"
fi

echo "test_cli_errors: $pass passed, $nbad failed"
[ $nbad -eq 0 ] || fail "$nbad of $((pass + nbad)) checks failed (the FAIL lines above)"
