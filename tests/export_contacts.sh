#!/bin/sh
# export_contacts.sh DILATO WORK — the contact network's exports (`dilato export --format
# vtk|lammps-data`, docs/series.md "Contacts") of a 60-grain run made with
# output.contacts = true, read by the real readers where they are installed:
#   * ParaView's pvbatch (legacy VTK reader, through the .vtk.series file):
#     tests/paraview_contacts.py compares every line cell, end point and cell array with
#     the series (h5py in pvbatch's Python); under xvfb-run when it cannot run without a
#     display; skipped, with a message, without pvbatch;
#   * LAMMPS (`lmp`): read_data of every frame's data file with atom style bond, then its
#     atom and bond counts against the series (grains + one atom per wall contact, one
#     bond per contact), and the bond types against the sliding flags; skipped without lmp.
# Always: one file per frame, the summary line, the refusals (--out -, an unknown
# format), and a series without the network exported as grains alone with a note.
. "$(dirname "$0")/lib.sh"
dilato=$1 work=$2
dl_workdir "$work"
dl_tiny_scene net.cfg \
  'output = { snapshot_every = 1; snapshot_subframes = 1; checkpoint_every = 3; contacts = true; };'
sed 's/contacts = true/contacts = false/' net.cfg > plain.cfg
"$dilato" run net.cfg --out run --quiet || fail "run"
"$dilato" run plain.cfg --out plain --quiet || fail "run without contacts"

mkdir -p out
"$dilato" export run/series.h5 --format vtk --out out/net 2> vtk.err || { cat vtk.err; fail "export vtk"; }
"$dilato" export run/series.h5 --format lammps-data --out out/net.data 2> data.err || { cat data.err; fail "export lammps-data"; }
nv=$(ls out/net_*.vtk | wc -l) nd=$(ls out/net_*.data | wc -l)
[ "$nv" -eq 7 ] && [ "$nd" -eq 7 ] || fail "$nv .vtk and $nd .data files (want 7 frames each)"
[ -f out/net.vtk.series ] || fail "no out/net.vtk.series"
grep -q "net_000000.vtk … out/net_000006.vtk: frames 0..6 of 7 (7 files, 60 grains, [1-9][0-9]* contacts, legacy VTK)" vtk.err ||
  fail "summary: $(cat vtk.err)"
grep -q "^LINES [1-9]" out/net_000003.vtk || fail "frame 3 has no line cells"
# refusals
"$dilato" export run/series.h5 --format vtk --out - > /dev/null 2> e1.txt
[ $? -eq 2 ] && grep -q "one file per frame" e1.txt || fail "--out - with vtk: $(cat e1.txt)"
"$dilato" export run/series.h5 --format vtu --out x > /dev/null 2> e2.txt
[ $? -eq 2 ] && grep -q "or vtk or lammps-data (the contact network)" e2.txt || fail "unknown format: $(cat e2.txt)"
# a series without the network: the grains alone, a note
"$dilato" export plain/series.h5 --format vtk --out out/plain --frames 0 2> p.err || fail "export of a plain series"
grep -q "stores no contact network" p.err && ! grep -q "^LINES" out/plain_000000.vtk &&
  grep -q "^POINTS 60 double" out/plain_000000.vtk || fail "plain series: $(cat p.err)"
echo "export_contacts.sh: 7 frames as .vtk and .data; refusals and a series without contacts ok"

py=$(dl_python h5py)
if command -v pvbatch > /dev/null 2>&1; then
  env -u DISPLAY pvbatch "$DILATO_SOURCE_DIR/tests/paraview_contacts.py" out/net run/series.h5 > pv.log 2>&1
  rc=$?
  if [ $rc -ne 0 ] && command -v xvfb-run > /dev/null 2>&1; then
    echo "export_contacts.sh: pvbatch without a display: exit $rc; again under xvfb-run"
    xvfb-run -a pvbatch "$DILATO_SOURCE_DIR/tests/paraview_contacts.py" out/net run/series.h5 > pv.log 2>&1
    rc=$?
  fi
  grep -E '^(ok|FAIL|paraview_contacts)' pv.log
  [ $rc -eq 0 ] && grep -q '^paraview_contacts: ok' pv.log || { tail -5 pv.log; fail "pvbatch exit $rc"; }
else
  echo "export_contacts.sh: pvbatch not installed (Debian: paraview python3-paraview): ParaView checks skipped"
fi

if command -v lmp > /dev/null 2>&1 && [ -n "$py" ]; then
  cat > in.check <<'LMP'
units lj
dimension 2
boundary f f p
atom_style bond
read_data ${f}
print "dilato-check atoms $(atoms) bonds $(bonds)"
LMP
  # what the series says each frame must hold: atoms = N + wall contacts, bonds = contacts,
  # sliding contacts = bonds of type 2
  "$py" - run/series.h5 > want.txt <<'PY' || fail "h5py could not read the series"
import sys, h5py
with h5py.File(sys.argv[1], "r") as f:
    n = f["particles/grains/position/value"].shape[1]
    ij, sl = f["contacts/ij"][()], f["contacts/sliding"][()]
    for k, (off, cnt) in enumerate(f["contacts/range/value"][()]):
        c = slice(off, off + cnt)
        print(k, n + int((ij[c, 1] < 0).sum()), cnt, int(sl[c].sum()))
PY
  while read -r k atoms bonds sliding; do
    file=$(printf 'out/net_%06d.data' "$k")
    got=$(lmp -log none -var f "$file" -in in.check 2>&1 | grep '^dilato-check')
    [ "$got" = "dilato-check atoms $atoms bonds $bonds" ] ||
      fail "lmp read_data $file: '$got', want atoms $atoms bonds $bonds ($(lmp -log none -var f "$file" -in in.check 2>&1 | grep ERROR))"
    t2=$(awk '/^Bonds/ { b = 1; next } b && NF == 4 && $2 == 2 { n++ } END { print n + 0 }' "$file")
    [ "$t2" -eq "$sliding" ] || fail "$file: $t2 bonds of type 2, the series has $sliding sliding contacts"
  done < want.txt
  echo "export_contacts.sh: lmp read every data file: atoms and bonds as the series has them ($(wc -l < want.txt) frames)"
else
  echo "export_contacts.sh: lmp (LAMMPS) or h5py not installed: the data files were not read by LAMMPS"
fi
echo "export_contacts.sh: ok"
