"""outside_readers.py RUN_DIR DILATO — a series and its exports read by tools nobody on
this project wrote (Debian's python3-h5py and python3-mdanalysis; run with /usr/bin/python3).
Prints one line per check; exits 1 on the first failure, 77 when h5py is missing.
MDAnalysis checks are skipped (with a message) when it is not installed."""
import os
import subprocess
import sys
import warnings

warnings.simplefilter("ignore")
run, dilato = sys.argv[1], sys.argv[2]
try:
    import h5py
    import numpy as np
except ImportError as e:
    print("outside_readers: skipped: no h5py/numpy (%s); Debian: apt-get install python3-h5py" % e)
    sys.exit(77)


def check(cond, what):
    print(("ok:   " if cond else "FAIL: ") + what)
    if not cond:
        sys.exit(1)


series = os.path.join(run, "series.h5")
with h5py.File(series, "r") as f:
    scene = f["parameters/scene"].asstr()[()]  # raised UnicodeDecodeError with 0.1.0
    check("ΔT" in scene, "h5py: scene text decodes as UTF-8 (asstr) and holds 'ΔT'")
    author = f["h5md/author"].attrs["name"]
    author = author.decode() if isinstance(author, bytes) else author
    check(author not in ("", "unknown"), "h5py: /h5md/author name = %r without $USER" % author)
    g = f["particles/grains"]
    pos = g["position/value"]
    nf, n = pos.shape[0], pos.shape[1]
    check(pos.shape[2] == 2, "h5py: position/value shape %s" % (pos.shape,))

    def unit(d):
        u = d.attrs.get("unit")
        return u.decode() if isinstance(u, bytes) else u

    for path, want in [("particles/grains/position/value", "d"),
                       ("particles/grains/position/time", "time"),
                       ("particles/grains/velocity/value", "d time-1"),
                       ("particles/grains/radius", "d"),
                       ("particles/grains/box/edges/value", "d"),
                       ("observables/ke/value", "mass d+2 time-2"),
                       ("observables/stress_yy/value", "mass time-2")]:
        check(unit(f[path]) == want, "h5py: %s unit = %r" % (path, unit(f[path])))
    box = g["box/edges/value"][()]
    check(box.shape == (nf, 2, 2) and np.all(box[:, 0, 1] == 0) and np.all(box[:, 1, 0] == 0),
          "h5py: box/edges is time-dependent, value shape %s: a diagonal edge matrix" % (box.shape,))
    edges = np.stack([box[:, 0, 0], box[:, 1, 1]], axis=1)
    check(np.all(edges[:, 0] == f["parameters"].attrs["width"]), "h5py: box edge 0 = (L, 0)")
    top = f["observables/top_bound/value"][()]
    check(np.all(edges[:, 1] == np.maximum.accumulate(top)),
          "h5py: box edge 1 = (0, H), H = running max of top_bound")
    check(all(isinstance(f["observables"][k], h5py.Group) and "value" in f["observables"][k]
              for k in f["observables"]),
          "h5py: every member of observables/ is an element with value")
    check("slice_edges" in f["parameters"], "h5py: slice_edges under parameters/")
    ids = g["id"][()]
    check(np.array_equal(ids, np.arange(n)), "h5py: particles/grains/id = 0..N-1")
    xy = pos[()]
    radius = g["radius"][()]
    step = g["position/step"][()]
    times = g["position/time"][()]
    diameter = float(f["parameters"].attrs["diameter"])

lmp = os.path.join(run, "export.lammpstrj")
xyz = os.path.join(run, "export.xyz")
for fmt, out in (("lammps", lmp), ("xyz", xyz)):
    subprocess.run([dilato, "export", series, "--format", fmt, "--out", out], check=True)

# extended XYZ, parsed by hand: header keys and exact values (17 digits)
with open(xyz) as fx:
    lines = fx.read().splitlines()
check(int(lines[0]) == n and 'Lattice="' in lines[1] and "Properties=species:S:1:pos:R:3" in lines[1],
      "extended XYZ: count line and Lattice/Properties header")
rows = [l.split() for l in lines[2:2 + n]]
check(all(float(r[1]) == xy[0, i, 0] and float(r[2]) == xy[0, i, 1] and int(r[5]) == i + 1
          for i, r in enumerate(rows)), "extended XYZ: frame 0 positions exact, ids = id + 1")
check(len(lines) == nf * (n + 2), "extended XYZ: %d frames" % nf)

# ASE reads the extended XYZ as it is (0.2.0's species "G" raised KeyError: 'G')
try:
    import ase.io
except ImportError:
    ase = None
    print("outside_readers: ASE not installed (Debian: python3-ase): its checks skipped")
if ase is not None:
    frames = ase.io.read(xyz, index=":", format="extxyz")
    check(len(frames) == nf and len(frames[0]) == n,
          "ASE extxyz: %d frames of %d atoms" % (len(frames), len(frames[0])))
    last = frames[-1]
    check(np.array_equal(last.positions[:, :2], xy[nf - 1]) and np.all(last.positions[:, 2] == 0.0),
          "ASE extxyz: positions of the last frame exact, z = 0")
    check(abs(last.cell[0, 0] - edges[-1, 0]) == 0 and abs(last.cell[1, 1] - edges[-1, 1]) == 0
          and abs(last.cell[2, 2] - diameter) < 1e-15,
          "ASE extxyz: cell = diag(L, H, d): %s" % (np.diag(last.cell),))
    check("radius" in last.arrays and np.all(last.arrays["radius"] >= radius)
          and np.all(last.arrays["radius"] <= radius * (1 + 0.01)),
          "ASE extxyz: per-grain radius array (current radius)")
    check(list(last.arrays["id"][:3]) == [1, 2, 3] and last.info.get("Step") == int(step[-1]),
          "ASE extxyz: ids and the frame's Step in info")
    lf = ase.io.read(lmp, index=":", format="lammps-dump-text")
    check(len(lf) == nf and np.allclose(lf[-1].positions[:, :2], xy[nf - 1], atol=1e-12),
          "ASE lammps-dump-text: %d frames, positions" % len(lf))

try:
    import MDAnalysis as mda
except ImportError:
    print("outside_readers: MDAnalysis not installed (Debian: python3-mdanalysis): its checks skipped")
    sys.exit(0)
print("MDAnalysis", mda.__version__)

# H5MD directly: MDAnalysis supports only 3-D boxes (docs/series.md says so)
from MDAnalysis.coordinates.H5MD import H5MDReader
try:
    H5MDReader(series)
    check(False, "MDAnalysis H5MD reader refuses a 2-D series")
except ValueError as e:
    check("3-dimensional" in str(e), "MDAnalysis H5MD reader refuses a 2-D series: %s" % e)

# everything else of the layout is what its reader accepts: a copy made 3-D (z = 0,
# dimension 3, the edge matrix extended by (0, 0, 1)) with MD units in place of the reduced ones loads, with
# the per-frame box and the observables
cp = os.path.join(run, "series-3d.h5")
with h5py.File(series, "r") as f, h5py.File(cp, "w") as o:
    for k in ("h5md", "parameters", "observables"):
        f.copy(k, o)
    gi, go = f["particles/grains"], o.create_group("particles/grains")
    for k in ("radius", "id"):
        gi.copy(k, go)
    for el in ("position", "velocity"):
        e = go.create_group(el)
        e["step"], e["time"] = gi[el + "/step"][()], gi[el + "/time"][()]
        v = gi[el + "/value"][()]
        e["value"] = np.concatenate([v, np.zeros(v.shape[:2] + (1,))], axis=2)
        e["time"].attrs["unit"] = "ps"
    go["position/value"].attrs["unit"] = "nm"
    go["velocity/value"].attrs["unit"] = "nm ps-1"
    b = go.create_group("box")
    b.attrs["dimension"] = 3
    b.attrs["boundary"] = [b"none", b"none", b"none"]
    eg = b.create_group("edges")
    eg["step"], eg["time"] = gi["box/edges/step"][()], gi["box/edges/time"][()]
    ev = gi["box/edges/value"][()]
    m = np.zeros((ev.shape[0], 3, 3))
    m[:, :2, :2], m[:, 2, 2] = ev, 1.0
    eg["value"] = m
r = H5MDReader(cp, convert_units=False)
check(r.n_atoms == n and r.n_frames == nf,
      "MDAnalysis H5MD: the 3-D copy loads (%d atoms, %d frames)" % (r.n_atoms, r.n_frames))
ts = r[nf - 1]
check(abs(ts.dimensions[1] - edges[-1, 1]) < 1e-4 and "phi" in ts.data
      and np.allclose(ts.positions[:, :2], xy[nf - 1], atol=1e-4),
      "MDAnalysis H5MD: per-frame box from box/edges, observables in ts.data, positions")
r.close()

# `dilato export --format h5md3`: a 3-D H5MD copy that MDAnalysis opens as it is, with
# the default unit conversion (0.2.0 had no such export: Universe(series.h5) fails)
h5md = os.path.join(run, "export.h5md")
subprocess.run([dilato, "export", series, "--format", "h5md3", "--out", h5md], check=True)
u = mda.Universe(h5md)
check(u.atoms.n_atoms == n and u.trajectory.n_frames == nf,
      "MDAnalysis Universe(export.h5md): %d atoms, %d frames" % (u.atoms.n_atoms, u.trajectory.n_frames))
worst = 0.0
for k, ts in enumerate(u.trajectory):
    worst = max(worst, float(np.max(np.abs(ts.positions[:, :2] - xy[k]))),
                float(np.max(np.abs(ts.positions[:, 2]))))
check(worst < 1e-5 * max(1.0, float(np.max(np.abs(xy)))),
      "MDAnalysis Universe(export.h5md): positions of every frame (float32: max |diff| %.2g), z = 0" % worst)
u.trajectory[nf - 1]
ts = u.trajectory.ts
check(abs(ts.dimensions[0] - edges[-1, 0]) < 1e-5 and abs(ts.dimensions[1] - edges[-1, 1]) < 1e-4
      and abs(ts.dimensions[2] - diameter) < 1e-6 and abs(ts.time - times[-1]) < 1e-6 * max(1.0, times[-1]),
      "MDAnalysis Universe(export.h5md): box %s and time of the frame" % (ts.dimensions[:3],))
check(ts.has_velocities and "phi" in ts.data and "ke" in ts.data,
      "MDAnalysis Universe(export.h5md): velocities, observables in ts.data (%s)" % sorted(ts.data))
u.trajectory.close()
with h5py.File(h5md, "r") as f:
    check(f["particles/trajectory/box"].attrs["dimension"] == 3
          and f["particles/trajectory/radius/value"].shape == (nf, n)
          and b"Angstrom stands for" in f["parameters"].attrs["units"],
          "h5py: export.h5md has a 3-D box, radius per frame, /parameters units note")

# the LAMMPS dump: MDAnalysis reads it as topology and trajectory
u = mda.Universe(lmp, format="LAMMPSDUMP", lammps_coordinate_convention="unscaled")
check(u.atoms.n_atoms == n and u.trajectory.n_frames == nf,
      "MDAnalysis LAMMPSDUMP: %d atoms, %d frames" % (u.atoms.n_atoms, u.trajectory.n_frames))
worst = 0.0
for k, ts in enumerate(u.trajectory):
    p = u.atoms.positions  # float32, in id order
    # MDAnalysis moves the box's lower corner (0, 0, -d/2) to the origin: z = 0 reads d/2
    worst = max(worst, float(np.max(np.abs(p[:, :2] - xy[k]))),
                float(np.max(np.abs(p[:, 2] - 0.5 * diameter))))
check(worst < 1e-5 * max(1.0, float(np.max(np.abs(xy)))),
      "MDAnalysis LAMMPSDUMP: positions of every frame equal the series (float32: max |diff| %.2g)" % worst)
u.trajectory[nf - 1]
check(abs(u.dimensions[0] - edges[-1, 0]) < 1e-5 and abs(u.dimensions[1] - edges[-1, 1]) < 1e-4,
      "MDAnalysis LAMMPSDUMP: box %s" % (u.dimensions[:3],))
print("outside_readers: ok")
