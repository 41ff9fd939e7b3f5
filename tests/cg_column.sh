#!/bin/sh
# cg_column.sh DILATO DILATO_CG CG_COLUMN WORK — dilato-cg on a settled column: a
# 300-grain column in a container 10 wide is rained in, settled and held for two cycles at
# ΔT = 0 with output.contacts = true; then
#   - tests/cg_column.c checks the momentum balance (walls' friction included), the
#     approach to the slice profile as the kernel widens and the bulk φ;
#   - the tool itself: profiles, a map (TSV, HDF5 + XDMF), the width scan and its plateau,
#     the balance it reports; refusals (no contact network, bad frame); the XDMF grid opened
#     by ParaView's default reader when pvbatch is installed (tests/paraview_cg.py).
. "$(dirname "$0")/lib.sh"
dilato=$1 cg=$2 checker=$3 work=$4
dl_workdir "$work"
cat > col.cfg <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
gravity = 9.81;
grains = { count = 300; seed = 3; };
container = { width = 10.0; };
deposition = { batch = 50; settle_ke = 1e-7; relax_steps = 20000; max_steps = 2000000; };
cycling = { amplitude = 0.0; steps_per_cycle = 2000; cycles = 2; };
output = { snapshot_every = 1; checkpoint_every = 2; contacts = true; };
CFG
"$dilato" run col.cfg --out run --quiet || fail "dilato run"
"$checker" run/series.h5 || fail "the checks of cg_column.c"
"$cg" --out a --map --scan-width 0.25:8:11 run/series.h5 > cg.log 2>&1 || { cat cg.log; fail "dilato-cg"; }
cat cg.log
grep -q 'vertical balance' cg.log || fail "no balance line"
res=$(sed -n 's/.*<= \([^ ]*\) of rho g.*/\1/p' cg.log)
awk -v r="$res" 'BEGIN { exit !(r + 0 < 2e-3) }' || fail "the tool's balance residual $res"
grep -q 'least sensitive from W = ' cg.log || fail "no least sensitive width"
# the plateau rule against its own table: with a loose threshold a plateau exists, and every
# step between two widths inside it is below the threshold
"$cg" --out p --no-plot --scan-width 0.25:8:11 --threshold 0.5 run/series.h5 > p.log 2>&1 || { cat p.log; fail "scan"; }
grep -q 'width plateau W = ' p.log || { cat p.log p/cg_width_series.tsv; fail "no plateau at threshold 0.5"; }
awk -F'\t' 'NR > 2 { k++; inp[k] = $5; sens[k] = $4 }
             END { for (j = 1; j < k; j++) { if (inp[j] && inp[j + 1] && sens[j] + 0 >= 0.5) bad = 1; n += inp[j] }
                   exit bad || n < 2 }' p/cg_width_series.tsv ||
  { cat p/cg_width_series.tsv; fail "the plateau column disagrees with the sensitivities"; }
for f in cg_profile_series.tsv cg_width_series.tsv cg_map_series.tsv cg_map_series.h5 cg_map_series.xdmf; do
  [ -s "a/$f" ] || fail "a/$f missing"
done
if command -v xmllint > /dev/null 2>&1; then xmllint --noout a/cg_map_series.xdmf || fail "XDMF not well formed"; fi
# refusals: a frame out of range; a series without contacts gives no stress, and no scan
"$cg" --out b --frame 99 run/series.h5 > e1.log 2>&1 && fail "frame 99 accepted"
grep -q 'not in the series' e1.log || { cat e1.log; fail "frame 99: message"; }
sed 's/contacts = true;//' col.cfg > noc.cfg
"$dilato" run noc.cfg --out noc --quiet || fail "dilato run (no contacts)"
"$cg" --out c --no-plot noc/series.h5 > e2.log 2>&1 || { cat e2.log; fail "no contacts: density only must work"; }
grep -q 'no contact network' e2.log || fail "no contacts: no warning"
"$cg" --out c --no-plot --scan-width 0.5:4:4 noc/series.h5 > e3.log 2>&1 && fail "scan without contacts accepted"
grep -q 'needs the contact network' e3.log || { cat e3.log; fail "scan without contacts: message"; }
if command -v pvbatch > /dev/null 2>&1; then
  env -u DISPLAY pvbatch "$DILATO_SOURCE_DIR/tests/paraview_cg.py" a/cg_map_series.xdmf > pv.log 2>&1
  rc=$?
  if [ $rc -ne 0 ] && command -v xvfb-run > /dev/null 2>&1; then
    xvfb-run -a pvbatch "$DILATO_SOURCE_DIR/tests/paraview_cg.py" a/cg_map_series.xdmf > pv.log 2>&1
    rc=$?
  fi
  grep -E '^(ok|FAIL)' pv.log
  [ $rc -eq 0 ] && grep -q '^paraview_cg: ok' pv.log || { tail -5 pv.log; fail "pvbatch exit $rc"; }
else
  echo "cg_column.sh: pvbatch not installed (Debian: paraview): the ParaView check skipped"
fi
echo "cg_column.sh: ok"
