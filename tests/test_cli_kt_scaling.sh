#!/bin/sh
# test_cli_kt_scaling.sh — contact.kt_scaling (docs/scene.md "The tangential stiffness")
# through the command line: `dilato check` prints the spring's law (slip rule and k_t
# scaling) and refuses an unknown value naming the file, its line, the key and the values
# it takes; a "reff" run's checkpoint is schema 5 and `dilato inspect` shows the scaling;
# `dilato diff` of a "reff" and a "constant" checkpoint names contact.kt_scaling; a branch
# that changes the scaling names it in its provenance line; `dilato resume` with the other
# scaling is refused naming it.
# Usage: test_cli_kt_scaling.sh PATH/TO/dilato
set -u
. "$(dirname "$0")/lib.sh"
BIN=${1:?usage: test_cli_kt_scaling.sh DILATO}
case "$BIN" in /*) ;; *) BIN=$(pwd)/$BIN ;; esac
dl_tmpdir; W=$dl_tmp
cd "$W" || exit 1
# four grains of unequal radii on the floor, touching, thrown sideways: contacts that slide
printf 'id,x,y,r,vx,vy,omega\n0,1.0,0.4,0.4,0.3,0,0\n1,1.999,0.6,0.6,0,0,0\n2,3.098,0.5,0.5,-0.2,0,0\n3,4.0,0.41,0.41,0,0,1\n' > g.csv
scene() { # NAME KT_SCALING [EXTRA]
  cat > "$1.cfg" <<CFG
effects = ["gravity", "normal_damping", "friction", "wall_friction", "dilation"];
grains = { file = "g.csv"; };
deposition = { enabled = false; };
container = { width = 6.0; };
contact = { kt_scaling = "$2"; };
cycling = { amplitude = 5e-3; steps_per_cycle = 400; cycles = 2; };
output = { checkpoint_every = 1; checkpoint_minutes = 0; report_seconds = 100; };
${3:-}
CFG
}
scene constant constant
scene reff reff
"$BIN" check constant.cfg > c.out 2> c.err || fail "check constant: $(cat c.err)"
grep -q "slip rule cut, k_t constant$" c.out || fail "check constant: $(cat c.out)"
"$BIN" check reff.cfg > c.out 2> c.err || fail "check reff: $(cat c.err)"
grep -q "slip rule cut, k_t reff (2 k_t r_eff / R)$" c.out || fail "check reff: $(cat c.out)"
# an unknown value: the file, its line, the key, the values it takes
scene bad linear
"$BIN" check bad.cfg > c.out 2> c.err && fail "check bad.cfg accepted kt_scaling = \"linear\""
grep -q 'bad.cfg:5: contact.kt_scaling = "linear": unknown tangential stiffness scaling (known: "constant": k_t for every contact, the default; "reff": 2 k_t r_eff / R' c.err ||
  fail "check bad.cfg: $(cat c.err)"
"$BIN" run bad.cfg --out B --quiet > /dev/null 2> r.err && fail "run bad.cfg accepted it"
grep -q 'bad.cfg:5: contact.kt_scaling = "linear"' r.err || fail "run bad.cfg: $(cat r.err)"
# runs of both scalings: their checkpoints, inspect and diff
"$BIN" run constant.cfg --out C --quiet > /dev/null 2> r.err || fail "run constant: $(cat r.err)"
"$BIN" run reff.cfg --out R --quiet > /dev/null 2> r.err || fail "run reff: $(cat r.err)"
ckc=$(ls C/restart/ckpt-*.h5 | tail -1)
ckr=$(ls R/restart/ckpt-*.h5 | tail -1)
[ -n "$ckc" ] && [ -n "$ckr" ] || fail "no checkpoints ($ckc, $ckr)"
"$BIN" inspect "$ckr" > i.out 2> i.err || fail "inspect $ckr: $(cat i.err)"
grep -q "^schema version: 5$" i.out || fail "inspect: $(cat i.out)"
grep -q "^k_t scaling:    reff (k_t,eff = 2 k_t r_eff / R" i.out || fail "inspect reff: $(cat i.out)"
grep -q "^slip rule:      cut" i.out || fail "inspect reff, slip rule: $(cat i.out)"
"$BIN" inspect "$ckc" > i.out 2> i.err || fail "inspect $ckc: $(cat i.err)"
grep -q "^k_t scaling:    constant (k_t for every contact)$" i.out || fail "inspect constant: $(cat i.out)"
"$BIN" diff "$ckr" "$ckc" > d.out 2> d.err; rc=$?
[ $rc = 4 ] || fail "diff of the two scalings exited $rc: $(cat d.out d.err)"
grep -q '^scene: contact.kt_scaling = "reff" vs "constant" (effects, not state)$' d.out || fail "diff: $(cat d.out)"
grep -q "^first differing field: " d.out || fail "diff: the states should differ: $(cat d.out)"
"$BIN" diff "$ckr" "$ckr" > d.out 2> d.err || fail "diff of a file with itself: $(cat d.out d.err)"
grep -q "kt_scaling" d.out && fail "diff of a file with itself names kt_scaling: $(cat d.out)"
# the two runs differ only by the scaling: the tangential forces differ, so the states do
cmp -s C/series.h5 R/series.h5 && fail "the two scalings wrote the same series"
# a branch that changes the scaling says so in its provenance (with grains.file: the
# source's grains came from a file, the branch's from the source)
cat > br.cfg <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "dilation"];
grains = { from = "R"; };
container = { width = 6.0; };
contact = { kt_scaling = "constant"; };
cycling = { amplitude = 5e-3; steps_per_cycle = 400; cycles = 3; };
output = { checkpoint_every = 1; checkpoint_minutes = 0; report_seconds = 100; };
CFG
"$BIN" run br.cfg --out BR --quiet > /dev/null 2> r.err || fail "branch: $(cat r.err)"
ckb=$(ls BR/restart/ckpt-*.h5 | tail -1)
"$BIN" inspect "$ckb" > i.out 2> i.err || fail "inspect branch: $(cat i.err)"
grep -q "^# dilato branch: physics that differs from the source: .*contact.kt_scaling$" i.out ||
  fail "branch provenance: $(grep 'dilato branch' i.out)"
grep -q "^k_t scaling:    constant" i.out || fail "branch inspect: $(cat i.out)"
# resuming the "reff" run with the other scaling is another physics: refused, naming it
"$BIN" resume "$ckr" --scene constant.cfg --until-cycle 3 --quiet > /dev/null 2> r.err && fail "resume with kt_scaling changed accepted"
grep -q "contact.kt_scaling" r.err || fail "resume refusal: $(cat r.err)"
echo "test_cli_kt_scaling: ok"
