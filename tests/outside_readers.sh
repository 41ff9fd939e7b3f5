#!/bin/sh
# outside_readers.sh DILATO WORK — a 60-grain run's series read by Debian's h5py and
# MDAnalysis, its `dilato export` files by ASE (extended XYZ, LAMMPS dump), MDAnalysis
# (LAMMPS dump, H5MD 3-D) and by hand: tests/outside_readers.py; its XDMF sidecar by
# ParaView's pvbatch: tests/paraview_xdmf.py. /usr/bin/python3 is Debian's (the python3 on
# PATH may be another build that does not see python3-h5py). Skipped (77) without h5py.
. "$(dirname "$0")/lib.sh"
dilato=$1 work=$2
py=$(dl_python) || dl_skip "no python3" # (outside_readers.py skips without h5py)
dl_workdir "$work"
dl_tiny_scene tiny.cfg '# a tiny column; the comment holds UTF-8 on purpose: ΔT, σ_yy' \
  'output = { snapshot_every = 1; snapshot_velocities = true; checkpoint_every = 3; };'
env -u USER "$dilato" run tiny.cfg --out run --quiet || fail "run"
"$py" "$DILATO_SOURCE_DIR/tests/outside_readers.py" run "$dilato" || exit $?
# ParaView (Debian: paraview python3-paraview): its default reader on the XDMF sidecar and
# the disks drawn by a Glyph (tests/paraview_xdmf.py). The script renders nothing, so
# pvbatch runs without a display; where it cannot, again under xvfb-run.
if command -v pvbatch > /dev/null 2>&1; then
  env -u DISPLAY pvbatch "$DILATO_SOURCE_DIR/tests/paraview_xdmf.py" run/series.xdmf > pv.log 2>&1
  rc=$?
  if [ $rc -ne 0 ] && command -v xvfb-run > /dev/null 2>&1; then
    echo "outside_readers.sh: pvbatch without a display: exit $rc; again under xvfb-run"
    xvfb-run -a pvbatch "$DILATO_SOURCE_DIR/tests/paraview_xdmf.py" run/series.xdmf > pv.log 2>&1
    rc=$?
  fi
  grep -E '^(ok|FAIL|paraview_xdmf)' pv.log
  [ $rc -eq 0 ] && grep -q '^paraview_xdmf: ok' pv.log ||
    { tail -5 pv.log; fail "pvbatch exit $rc"; }
else
  echo "outside_readers.sh: pvbatch not installed (Debian: paraview python3-paraview): ParaView checks skipped"
fi
echo "outside_readers.sh: ok"
