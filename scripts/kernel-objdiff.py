#!/usr/bin/env python3
"""kernel-objdiff.py — compare the force kernel variants of two compiled force.c objects,
function by function (dl__pairs_<path>_<k>, dl__grains_<path>_<k>, src/force.c).

A change that must leave the default variants' code alone (a new effect bit, a law
written once elsewhere) is checked by compiling the old and the new src/force.c with the
same flags and comparing their disassembly here: instructions and operands, with the
absolute addresses of branch targets left out (the function-relative <sym+off> kept).
  --mask-disp  also leave out memory displacements (-0x..(%reg)): for two objects
               compiled against different struct layouts (a member added to struct
               dl_sim moves the offsets, not the instructions).
Prints each variant that differs and a summary line; exit 0 when every variant present
in both objects is identical, 1 otherwise.

usage: kernel-objdiff.py OLD.o NEW.o [--mask-disp]
Example, the old force.c against the new headers (copied out of its folder, so that its
"..." includes resolve through -I), with the flags of the build's
CMakeFiles/dilato.dir/flags.make:
  cp OLD/src/force.c /tmp/force_old.c
  cc $FLAGS -Iinclude -Isrc -Ibuild/generated -c /tmp/force_old.c -o old.o
  cc $FLAGS -Iinclude -Isrc -Ibuild/generated -c src/force.c -o new.o
  scripts/kernel-objdiff.py old.o new.o
"""
import re
import subprocess
import sys

KERNEL = re.compile(r"dl__(pairs|grains)_(base|avx2|avx512)_[0-7]+$")


def functions(path, mask):
    out = subprocess.run(["objdump", "-d", "--no-show-raw-insn", path], capture_output=True, text=True,
                         check=True).stdout
    fs, cur = {}, None
    for line in out.splitlines():
        m = re.match(r"^[0-9a-f]+ <(.+)>:$", line)
        if m:
            cur = m.group(1)
            fs[cur] = []
            continue
        m = re.match(r"^\s*[0-9a-f]+:\s*(.*)$", line)
        if cur is None or not m:
            continue
        ins = re.sub(r"\b[0-9a-f]+ <", "<", m.group(1))  # absolute branch targets
        if mask:
            ins = re.sub(r"-?0x[0-9a-f]+\(", "D(", ins)  # struct displacements
        fs[cur].append(ins)
    return fs


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    if len(args) != 2:
        sys.stderr.write(__doc__)
        return 2
    mask = "--mask-disp" in sys.argv
    old, new = functions(args[0], mask), functions(args[1], mask)
    ko = sorted(k for k in old if KERNEL.match(k))
    kn = sorted(k for k in new if KERNEL.match(k))
    same = differ = 0
    for k in ko:
        if k not in new:
            continue
        if old[k] == new[k]:
            same += 1
            continue
        differ += 1
        n = sum(1 for x, y in zip(old[k], new[k]) if x != y) + abs(len(old[k]) - len(new[k]))
        print(f"differs: {k} ({len(old[k])} vs {len(new[k])} instructions, {n} lines differ)")
    only_old = sum(1 for k in ko if k not in new)
    only_new = sum(1 for k in kn if k not in old)
    print(f"{args[0]} vs {args[1]}{' (displacements masked)' if mask else ''}: {same} variants identical, "
          f"{differ} differ; {only_old} only in the first, {only_new} only in the second")
    return 0 if differ == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
