"""paraview_xdmf.py SERIES.xdmf — run by ParaView's pvbatch (tests/outside_readers.sh):
the sidecar opened with ParaView's default reader, as File > Open does (OpenDataFile
picks Xdmf3ReaderS in 5.11, which crashed on the sidecar of 0.2.0), every frame at its
time with every grain where the series has it, and the disks drawn as the docs say (a
Glyph: sphere of diameter 1 scaled by radius x 2) covering exactly the grains' extent.
Prints one line per check; exits 1 on the first failure."""
import sys

from paraview import servermanager as sm
from paraview.simple import Glyph, OpenDataFile


def check(cond, what):
    print(("ok:   " if cond else "FAIL: ") + what)
    sys.stdout.flush()
    if not cond:
        sys.exit(1)


xdmf = sys.argv[1]
h5 = xdmf[:-len(".xdmf")] + ".h5"
r = OpenDataFile(xdmf)
check(r is not None and r.GetXMLName().startswith("Xdmf3Reader"),
      "ParaView's default reader for %s: %s" % (xdmf, r.GetXMLName() if r else None))
times = list(r.TimestepValues)
try:
    import h5py
    import numpy as np
    with h5py.File(h5, "r") as f:
        pos = f["particles/grains/position/value"][()]
        want_t = f["particles/grains/position/time"][()]
        radius = f["particles/grains/radius"][()]
except ImportError:
    print("paraview_xdmf: no h5py in pvbatch's Python: positions not compared")
    pos = None
n_frames = len(times)
check(n_frames > 1 and (pos is None or n_frames == pos.shape[0]),
      "%d time steps (the series has %s frames)" % (n_frames, "?" if pos is None else pos.shape[0]))


def block(data):
    while data.IsA("vtkMultiBlockDataSet"):
        data = data.GetBlock(0)
    return data


worst = 0.0
for k, t in enumerate(times):
    r.UpdatePipeline(t)
    b = block(sm.Fetch(r))
    if pos is None:
        check(b.GetNumberOfPoints() > 0, "frame %d: %d points" % (k, b.GetNumberOfPoints()))
        continue
    n = pos.shape[1]
    if b.GetNumberOfPoints() != n or abs(t - want_t[k]) > 1e-9 * max(1.0, abs(want_t[k])):
        check(False, "frame %d at t = %g: %d points (want %d at t = %g)" % (k, t, b.GetNumberOfPoints(), n, want_t[k]))
    for i in range(n):
        p = b.GetPoint(i)
        worst = max(worst, abs(p[0] - pos[k, i, 0]), abs(p[1] - pos[k, i, 1]), abs(p[2]))
if pos is not None:
    check(worst == 0.0, "every frame: %d points at the series' positions and times (max |diff| %g)"
          % (pos.shape[1], worst))
    ids = b.GetPointData().GetArray("id")
    rad = b.GetPointData().GetArray("radius")
    check(ids is not None and rad is not None and ids.GetValue(7) == 7 and rad.GetValue(7) == radius[7],
          "point arrays id and radius")

# the disks: Glyph with a sphere of diameter 1 scaled by radius x 2 (docs/series.md)
g = Glyph(Input=r, GlyphType="Sphere")
g.ScaleArray = ["POINTS", "radius"]
g.ScaleFactor = 2.0
g.GlyphMode = "All Points"
g.GlyphType.ThetaResolution = 16  # points at 0, 90, 180, 270 degrees
g.GlyphType.PhiResolution = 17    # odd: the equator (z = 0) is a ring of the sphere
g.UpdatePipeline(times[-1])
bx = block(sm.Fetch(g)).GetBounds()
if pos is not None:
    k = n_frames - 1
    want = (float(np.min(pos[k, :, 0] - radius)), float(np.max(pos[k, :, 0] + radius)),
            float(np.min(pos[k, :, 1] - radius)), float(np.max(pos[k, :, 1] + radius)))
    err = max(abs(bx[j] - want[j]) for j in range(4))
    check(err < 1e-5 * max(1.0, abs(want[3])),
          "Glyph (sphere, radius x 2): bounds %s = the disks' extent %s" % (bx[:4], want))
print("paraview_xdmf: ok")
