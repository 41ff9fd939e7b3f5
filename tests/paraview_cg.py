"""paraview_cg.py CG_MAP.xdmf — run by pvbatch (tests/cg_column.sh): dilato-cg's map opened
with ParaView's default reader, as File > Open does: a structured 2-D grid with the fields
of the map, and its sigma_yy compressive (> 0) somewhere, largest near the floor."""
import sys

from paraview import servermanager as sm
from paraview.simple import OpenDataFile


def check(cond, what):
    print(("ok:   " if cond else "FAIL: ") + what)
    sys.stdout.flush()
    if not cond:
        sys.exit(1)


r = OpenDataFile(sys.argv[1])
check(r is not None, "a reader for %s: %s" % (sys.argv[1], r.GetXMLName() if r else None))
r.UpdatePipeline()
d = sm.Fetch(r)
if d.IsA("vtkMultiBlockDataSet") or d.IsA("vtkCompositeDataSet"):
    it = d.NewIterator()
    it.InitTraversal()
    d = it.GetCurrentDataObject()
check(d is not None and d.GetNumberOfPoints() > 100, "a grid of %d points" % (d.GetNumberOfPoints() if d else 0))
pd = d.GetPointData()
names = [pd.GetArrayName(k) for k in range(pd.GetNumberOfArrays())]
for want in ("rho", "phi", "syy", "sxy", "wall_fy"):
    check(want in names, "field %s among %s" % (want, names))
lo, hi = pd.GetArray("syy").GetRange()
check(hi > 0 and hi > 10 * abs(lo), "sigma_yy compressive: range %g .. %g" % (lo, hi))
b = d.GetBounds()
check(b[0] < 0 < 10 < b[1] and b[2] < 0 < 30 < b[3] and b[4] == b[5] == 0,
      "the map in the x-y plane across the container (10 d) and up the column: bounds %s" % (b,))
print("paraview_cg: ok")
