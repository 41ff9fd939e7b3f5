#!/usr/bin/env python3
"""max |Δx|, |Δv| between two LAMMPS 'id x y vx vy' dumps (sorted by id)."""
import sys
def load(p):
    rows = open(p).read().split("ITEM: ATOMS")[1].strip().splitlines()[1:]
    return [list(map(float, r.split()[1:])) for r in rows]
a, b = load(sys.argv[1]), load(sys.argv[2])
dx = max(max(abs(p[0]-q[0]), abs(p[1]-q[1])) for p, q in zip(a, b))
dv = max(max(abs(p[2]-q[2]), abs(p[3]-q[3])) for p, q in zip(a, b))
vmax = max(max(abs(p[2]), abs(p[3])) for p in a)
print(f"max|dx|={dx:.3e} max|dv|={dv:.3e} (max|v|={vmax:.3e})")
