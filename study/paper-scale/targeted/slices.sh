#!/bin/sh
# slices.sh — where in the column a sudden compaction happens (docs/paper-scale.md,
# claim 4: the collapses of the μ = 1 and k_n 1e4 packings). Reads a run's series (H5MD,
# frames at phase 0 of each cycle) and prints, per slice of the height at CYCLE_A, the
# grains' displacement between the frames of CYCLE_A and CYCLE_B: the number of grains,
# how many moved by more than 0.1 d, the median |displacement| and the median vertical
# displacement, in diameters; the header lines give the column height, the coordination
# and φ at both frames.
#   study/paper-scale/targeted/slices.sh SERIES.h5 CYCLE_A CYCLE_B [SLICE_D] [LABEL]
# SLICE_D: the slice thickness (default 20 d); LABEL: the first comment line (default the
# file's path). Seconds.
set -eu
[ $# -ge 3 ] || { echo "usage: slices.sh SERIES.h5 CYCLE_A CYCLE_B [SLICE_D] [LABEL]" >&2; exit 2; }
py=""
for c in ${PYTHON:-} /usr/bin/python3 python3; do
  "$c" -c "import h5py, numpy" 2> /dev/null && { py=$c; break; }
done
[ -n "$py" ] || { echo "slices.sh: needs a python3 with h5py and numpy (Debian: python3-h5py)" >&2; exit 1; }
"$py" - "$1" "$2" "$3" "${4:-20}" "${5:-$1}" <<'PY'
import sys
import h5py, numpy as np
path, ca, cb, dh, label = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5]
def die(msg):
    sys.stderr.write("slices.sh: %s: %s\n" % (path, msg)); sys.exit(1)
try:
    ca, cb, dh = int(ca), int(cb), float(dh)
except ValueError:
    sys.stderr.write("slices.sh: CYCLE_A and CYCLE_B must be whole numbers, SLICE_D a number\n"); sys.exit(2)
if not dh > 0 or ca >= cb:
    sys.stderr.write("slices.sh: need CYCLE_A < CYCLE_B and SLICE_D > 0\n"); sys.exit(2)
try:
    f = h5py.File(path, "r")
except OSError as e:
    die("cannot open: %s" % e)
need = ["observables/cycle/value", "observables/cycle/step", "observables/phase/value",
        "particles/grains/position/value", "particles/grains/position/step"]
for k in need:
    if k not in f: die("no %s (not a dilato series?)" % k)
obs = lambda k: f["observables/%s/value" % k][:] if ("observables/%s/value" % k) in f else None
cyc, ostep, phase = obs("cycle"), f["observables/cycle/step"][:], obs("phase")
pstep = f["particles/grains/position/step"][:]
def frame(c):
    i = np.nonzero((cyc == c) & (phase == 0))[0]
    if len(i) == 0: die("no frame at phase 0 of cycle %d (cycles %d..%d)" % (c, cyc.min(), cyc.max()))
    j = np.nonzero(pstep == ostep[i[0]])[0]
    if len(j) == 0: die("no positions at step %d (cycle %d)" % (ostep[i[0]], c))
    return i[0], j[0]
(oa, pa), (ob, pb) = frame(ca), frame(cb)
pos = f["particles/grains/position/value"]
A, B = pos[pa], pos[pb]
d = B - A
y = A[:, 1]
dist = np.hypot(d[:, 0], d[:, 1])
def at(k, i):
    v = obs(k)
    return "%g" % v[i] if v is not None else "nan"
print("# %s: grain displacement between the frames of cycles %d and %d, per %g d slice of the height at cycle %d"
      % (label, ca, cb, dh, ca))
print("# column height %s -> %s d, coordination %s -> %s, phi %s -> %s"
      % (at("height", oa), at("height", ob), at("coordination", oa), at("coordination", ob), at("phi", oa), at("phi", ob)))
print("h_lo\th_hi\tgrains\tmoved_over_0.1d\tmedian_displacement_d\tmedian_dy_d")
k = 0
while k * dh <= y.max():
    m = (y >= k * dh) & (y < (k + 1) * dh)
    if m.any():
        print("%g\t%g\t%d\t%d\t%.4g\t%.4g" % (k * dh, (k + 1) * dh, m.sum(), (dist[m] > 0.1).sum(),
                                            np.median(dist[m]), np.median(d[m, 1])))
    k += 1
PY
