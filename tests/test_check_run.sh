#!/bin/sh
# test_check_run.sh — `dilato check` and `dilato run` agree on every refusal of a grain
# file: each bad file below is refused by both (check exit 1, run exit 1 or 3), with the
# same reason, and a good one is accepted by both. Before, check accepted a grain at
# 1e300 that run then refused, and a grain at 5e8 crashed both (the neighbour grid's
# int32 cell index overflowed).
# Usage: test_check_run.sh DILATO
set -u
. "$(dirname "$0")/lib.sh"
BIN=${1:?usage: test_check_run.sh DILATO}
dl_tmpdir; T=$dl_tmp
cd "$T" || fail "cannot enter $T"
cat > s.cfg <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "dilation"];
grains = { file = "g.csv"; };
deposition = { enabled = false; };
container = { width = 10.0; };
cycling = { amplitude = 5e-3; steps_per_cycle = 400; cycles = 1; };
output = { report_seconds = 100; };
CFG
n=0
# X Y R of a third grain beside two at (2, 0.5) and (4, 0.5); REASON a phrase both must give
while IFS='|' read -r x y r reason; do
  [ -n "$x" ] || continue
  printf 'id,x,y,r,vx,vy,omega\n0,2,0.5,0.5,0,0,0\n1,4,0.5,0.5,0,0,0\n2,%s,%s,%s,0,0,0\n' "$x" "$y" "$r" > g.csv
  rm -rf o
  "$BIN" check s.cfg > c.out 2> c.err; rc=$?
  timeout 120 "$BIN" run s.cfg --out o --quiet > r.out 2> r.err; rr=$?
  if [ "$reason" = ok ]; then
    [ $rc -eq 0 ] && [ $rr -eq 0 ] || { cat c.err r.err >&2; fail "grain ($x, $y, r $r): check $rc, run $rr, expected both 0"; }
  else
    [ $rc -eq 1 ] || { cat c.out c.err >&2; fail "grain ($x, $y, r $r): check exited $rc, run $rr: check must refuse what run refuses"; }
    [ $rr -eq 1 ] || [ $rr -eq 3 ] || { cat r.err >&2; fail "grain ($x, $y, r $r): run exited $rr"; }
    grep -q "$reason" c.err || { cat c.err >&2; fail "grain ($x, $y, r $r): check does not say '$reason'"; }
    grep -q "$reason" r.err || { cat r.err >&2; fail "grain ($x, $y, r $r): run does not say '$reason'"; }
  fi
  n=$((n + 1))
done <<'CASES'
6|0.5|0.5|ok
6|1e300|0.5|grain height 1e+300
6|2e9|0.5|grain height 2e+09
6|5e8|0.5|grain height 5e+08 needs a grid
6|nan|0.5|y = nan: must be finite
6|inf|0.5|y = inf: must be finite
6|0.5|-1|r = -1: must be > 0
6|0.5|0|r = 0: must be > 0
11|0.5|0.5|grain outside the container
6|-3|0.5|grain outside the container
6|0.5|6|grain outside the container
2|0.5|0.5|same position as the grain at line 2
2.0000001|0.5|0.5|grains 0 and 2 overlap by 0.9979 d (limit 0.25 d)
2.3|0.5|0.5|grains 0 and 2 overlap by 0.6985 d (limit 0.25 d)
CASES
# a frictionless scene has no ΔT_c: check says so instead of printing ΔT/ΔT_c as NaN
printf 'id,x,y,r,vx,vy,omega\n0,2,0.5,0.5,0,0,0\n1,4,0.5,0.5,0,0,0\n' > g.csv
sed 's/^container = .*/container = { width = 10.0; };\ncontact = { mu = 0.0; };/' s.cfg > mu0.cfg
"$BIN" check mu0.cfg > c.out 2> c.err || { cat c.err >&2; fail "check of the mu = 0 scene exited $?"; }
grep -q "ΔT = 0.005 = no ΔT_c (ΔT_c = 0: μ = 0, k_t = " c.out || { cat c.out >&2; fail "check of the mu = 0 scene does not say there is no ΔT_c"; }
grep -qi "nan" c.out && { cat c.out >&2; fail "check prints a NaN"; }
echo "check and run agree on $n grain files (1 good, $((n - 1)) refused by both with the same reason); ok"
