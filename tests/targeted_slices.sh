#!/bin/sh
# targeted_slices.sh SOURCE WORK — study/paper-scale/targeted/slices.sh on a
# hand-made series: 40 grains on a vertical line, those above 20 d lowered by 0.5 d between
# cycles 1 and 2 (a frame at phase 0.5 between them is not a cycle's frame): per 10 d slice
# the grain count, the grains moved over 0.1 d and the median displacements; a cycle the
# series lacks and a file that is not a series are named. Skipped (77) without h5py.
src=$1 work=$2
t="$src/study/paper-scale/targeted/slices.sh"
py=/usr/bin/python3
[ -x $py ] || py=$(command -v python3)
[ -n "$py" ] && "$py" -c "import h5py, numpy" 2> /dev/null || { echo "targeted_slices: skipped: no h5py"; exit 77; }
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
"$py" - <<'PY'
import h5py, numpy as np
n = 40
y = np.arange(n) + 0.5                       # 0.5 … 39.5 d
frames = []
for c, ph, dy in ((0, 0.0, 0.0), (1, 0.0, 0.0), (1, 0.5, -9.0), (2, 0.0, -0.5)):
    p = np.zeros((n, 2)); p[:, 1] = y
    p[y > 20, 1] += dy
    frames.append((c, ph, p))
with h5py.File("series.h5", "w") as f:
    steps = np.arange(len(frames)) * 100
    for k, v in (("cycle", [c for c, _, _ in frames]), ("phase", [ph for _, ph, _ in frames]),
                 ("height", [40.0, 40.0, 31.0, 39.5]), ("phi", [0.8, 0.8, 0.9, 0.81])):
        f["observables/%s/value" % k] = np.array(v)
        f["observables/%s/step" % k] = steps
    f["particles/grains/position/value"] = np.array([p for _, _, p in frames])
    f["particles/grains/position/step"] = steps
with h5py.File("other.h5", "w") as f:
    f["x"] = 1
PY
sh "$t" series.h5 1 2 10 test > out.tsv 2> err.txt || fail "slices.sh failed: $(cat err.txt)"
grep -qx '# column height 40 -> 39.5 d, coordination nan -> nan, phi 0.8 -> 0.81' out.tsv || fail "header: $(sed -n 2p out.tsv)"
[ "$(tail -n +4 out.tsv | tr '\t' ' ' | tr '\n' '|')" = "0 10 10 0 0 0|10 20 10 0 0 0|20 30 10 10 0.5 -0.5|30 40 10 10 0.5 -0.5|" ] ||
  fail "slices: $(tail -n +4 out.tsv)"
if sh "$t" series.h5 1 7 > /dev/null 2> err.txt; then fail "a missing cycle accepted"; fi
grep -q "series.h5: no frame at phase 0 of cycle 7 (cycles 0..2)" err.txt || fail "missing cycle: $(cat err.txt)"
if sh "$t" other.h5 0 1 > /dev/null 2> err.txt; then fail "a file without a series accepted"; fi
grep -q "other.h5: no observables/cycle/value (not a dilato series?)" err.txt || fail "not a series: $(cat err.txt)"
if sh "$t" series.h5 2 1 > /dev/null 2> err.txt; then fail "CYCLE_A > CYCLE_B accepted"; fi
grep -q "need CYCLE_A < CYCLE_B" err.txt || fail "order: $(cat err.txt)"
echo "targeted_slices: all passed"
