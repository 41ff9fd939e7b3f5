"""paraview_contacts.py PREFIX SERIES.h5 — run by ParaView's pvbatch (tests/export_contacts.sh):
the files PREFIX_*.vtk of `dilato export --format vtk` opened through PREFIX.vtk.series,
as ParaView's File > Open does (one time series at the frames' times, the legacy VTK
reader), and every frame compared with the series read by h5py: one line cell per contact, its end points (grain
centres; for a wall contact the grain and its point on the wall), the point data radius
and id, the cell data fn, ft, sliding, i, j and force equal to /contacts, and every pair's
line no longer than the two radii (the grains overlap). Prints one line per check; exits
1 on the first failure."""
import glob
import sys

from paraview import servermanager as sm
from paraview.simple import OpenDataFile

import h5py
import numpy as np
from vtk.util.numpy_support import vtk_to_numpy


def check(cond, what):
    print(("ok:   " if cond else "FAIL: ") + what)
    sys.stdout.flush()
    if not cond:
        sys.exit(1)


prefix, h5 = sys.argv[1], sys.argv[2]
files = sorted(glob.glob(prefix + "_*.vtk"))
r = OpenDataFile(prefix + ".vtk.series")
check(r is not None and r.GetXMLName() == "LegacyVTKFileReader",
      "ParaView opens %s.vtk.series (%d files) with %s" % (prefix, len(files), r.GetXMLName() if r else None))
times = list(r.TimestepValues)
with h5py.File(h5, "r") as f:
    rng = f["contacts/range/value"][()]
    ij = f["contacts/ij"][()]
    fn = f["contacts/fn"][()]
    ft = f["contacts/ft"][()]
    sl = f["contacts/sliding"][()]
    force = f["contacts/force"][()]
    point = f["contacts/point"][()]
    pos = f["particles/grains/position/value"][()]
    want_t = f["particles/grains/position/time"][()]
    r0 = f["particles/grains/radius"][()]
    amp = f["parameters"].attrs["amplitude"]
    phase = f["observables/phase/value"][()]
check(len(times) == len(files) == rng.shape[0] and np.allclose(times, want_t, rtol=1e-15, atol=0),
      "%d time steps at the frames' times, %d files, %d frames in the series" % (len(times), len(files), rng.shape[0]))
n = pos.shape[1]
worst = 0.0
lines = 0
for k, t in enumerate(times):
    r.UpdatePipeline(t)
    d = sm.Fetch(r)
    off, cnt = rng[k]
    c = slice(off, off + cnt)
    walls = int((ij[c, 1] < 0).sum())
    if d.GetNumberOfLines() != cnt or d.GetNumberOfPoints() != n + walls:
        check(False, "frame %d: %d lines, %d points (want %d contacts, %d + %d points)"
              % (k, d.GetNumberOfLines(), d.GetNumberOfPoints(), cnt, n, walls))
    lines += cnt
    pd, cd = d.GetPointData(), d.GetCellData()
    for name in ("radius", "id"):
        if pd.GetArray(name) is None:
            check(False, "frame %d: no point array %s" % (k, name))
    rad = vtk_to_numpy(pd.GetArray("radius"))
    ids = vtk_to_numpy(pd.GetArray("id"))
    want_rad = r0 * (1 + amp * 0.5 * (1 - np.cos(2 * np.pi * phase[k])))
    pts = vtk_to_numpy(d.GetPoints().GetData())
    worst = max(worst, np.abs(pts[:n, :2] - pos[k]).max(), np.abs(rad[:n] - want_rad).max())
    if not (ids[:n] == np.arange(n)).all() or not (ids[n:] == ij[c, 1][ij[c, 1] < 0]).all():
        check(False, "frame %d: point ids are not the grain ids, then the walls' -1/-2/-3" % k)
    if cnt == 0:
        continue
    got = {}
    for name in ("fn", "ft", "sliding", "i", "j", "force"):
        a = cd.GetArray(name)
        if a is None or a.GetNumberOfTuples() != cnt:
            check(False, "frame %d: cell array %s missing or not %d tuples" % (k, name, cnt))
        got[name] = vtk_to_numpy(a)
    worst = max(worst, np.abs(got["fn"] - fn[c]).max(), np.abs(got["ft"] - ft[c]).max(),
                np.abs(got["force"][:, :2] - force[c]).max())
    if not ((got["sliding"] == sl[c]).all() and (got["i"] == ij[c, 0]).all() and (got["j"] == ij[c, 1]).all()):
        check(False, "frame %d: sliding, i or j differ from the series" % k)
    conn = vtk_to_numpy(d.GetLines().GetConnectivityArray()).reshape(-1, 2)
    if not (conn[:, 0] == ij[c, 0]).all():
        check(False, "frame %d: a line does not start at grain i" % k)
    pair = ij[c, 1] >= 0
    if not (conn[pair, 1] == ij[c, 1][pair]).all():
        check(False, "frame %d: a pair's line does not end at grain j" % k)
    if np.abs(pts[conn[~pair, 1], :2] - point[c][~pair]).max(initial=0.0) > 1e-12:
        check(False, "frame %d: a wall contact's line does not end at its point on the wall" % k)
    a, b = conn[pair, 0], conn[pair, 1]
    length = np.hypot(*(pts[b, :2] - pts[a, :2]).T)
    if not (length < rad[a] + rad[b]).all():
        check(False, "frame %d: a pair line is longer than the two radii" % k)
check(lines > 0, "%d contacts in %d frames: lines, points and cell data as the series has them" % (lines, len(times)))
check(worst < 1e-12, "values read back exactly from 17 digits: largest difference %.3g" % worst)
print("paraview_contacts: ok")
