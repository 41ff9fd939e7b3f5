#!/usr/bin/env python3
"""run_peer.py — dilato against its reference peer LAMMPS, side by side, on one machine.

Runs dilato's throughput benchmark (bench/throughput on the settled paper packing) and
LAMMPS' paper deck (bench/lammps/run_lammps.sh) in the same run, alternating the two
programs, REPS repetitions, at 1 and 2 threads (dilato, OpenMP) / ranks (LAMMPS, MPI),
and prints the per-repetition figures, the medians, the ratio dilato/LAMMPS per core and
at 2 threads, and the time of a paper run (7500 grains x 75000 steps x 1000 cycles) that
each program's measured median implies.

    bench/run_peer.py [--build build-bench] [--reps 3] [--target 12] [--out FILE] [--packing-only]
    bench/run_peer.py --summarize FILE      # summary of a stopped run's rows

* The dilato packing is the paper scene (examples/paper/paper.cfg) deposited once by
  bench/make_packing and cached as bench/cache/paper.csv (git-ignored; about 1.5 min on a
  quiet 2-core machine). LAMMPS deposits its own packing (bench/lammps/cache/); both
  contact numbers z are printed so the reader sees that the packings are comparable.
* Segment lengths: a short calibration run of each program/thread count picks the step
  count so that every timed segment lasts about TARGET seconds (at least 10 s). A segment
  that ends up shorter than 10 s is flagged, not corrected.
* Load: the load average and the machine-wide CPU busy fraction (/proc/stat) before and
  after, and each program's CPU share, are printed. On a shared machine the figures are
  pessimistic for both programs; compare them only side by side as here.
* Nothing is extrapolated except the paper-run estimate, which is the measured median
  throughput applied to 5.625e11 particle-steps (it is labelled as an estimate).
Exit status: 0 on success, 1 when dilato's 1- and 2-thread states differ, 2 on errors.
"""
import argparse
import datetime
import hashlib
import os
import platform
import re
import socket
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
PAPER_PSTEPS = 7500.0 * 75000.0 * 1000.0
N = 7500


def die(msg):
    print(f"run_peer: {msg}", file=sys.stderr)
    sys.exit(2)


def log(msg):
    print(f"run_peer: {msg}", file=sys.stderr, flush=True)


def cpu_times():
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    idle = v[3] + v[4]
    return sum(v), idle


def loadavg():
    with open("/proc/loadavg") as f:
        return float(f.read().split()[0])


def timed(cmd, **kw):
    """Run cmd, return (stdout, wall seconds, CPU share of one core in %)."""
    with tempfile.NamedTemporaryFile("r", suffix=".time") as tf:
        full = (["/usr/bin/time", "-f", "%e %U %S", "-o", tf.name] + cmd
                if os.access("/usr/bin/time", os.X_OK) else cmd)
        p = subprocess.run(full, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)
        if p.returncode != 0:
            sys.stderr.write(p.stderr)
            die(f"command failed ({p.returncode}): {' '.join(cmd)}")
        try:
            e, u, s = (float(x) for x in open(tf.name).read().split()[-3:])
            share = 100.0 * (u + s) / e if e > 0 else float("nan")
        except (ValueError, OSError):
            e, share = float("nan"), float("nan")
    return p.stdout, e, share


def ensure_packing(build, cache):
    """bench/cache/paper.csv from make_packing on examples/paper/paper.cfg (cached)."""
    cfg = os.path.join(ROOT, "examples", "paper", "paper.cfg")
    os.makedirs(cache, exist_ok=True)
    gi = os.path.join(cache, ".gitignore")
    if not os.path.exists(gi):
        with open(gi, "w") as f:
            f.write("*\n")
    csv = os.path.join(cache, "paper.csv")
    keyf = os.path.join(cache, "paper.key")
    key = hashlib.sha256(open(cfg, "rb").read()).hexdigest()[:16]
    if os.path.exists(csv) and os.path.exists(keyf) and open(keyf).read().strip() == key:
        return csv, cfg
    log("depositing the paper packing (7500 grains, one thread; about 1.5 min) ...")
    part = csv + ".part"
    p = subprocess.run([os.path.join(build, "bench", "make_packing"), cfg, part, "1"],
                       stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        sys.stderr.write(p.stderr)
        die("make_packing failed")
    sys.stderr.write(p.stderr.splitlines()[-1] + "\n")
    os.replace(part, csv)
    with open(keyf, "w") as f:
        f.write(key + "\n")
    return csv, cfg


DL_ROW = re.compile(r"^(\d+)\s+([12])\s+(\S+)\s+(\S+)\s+([0-9a-f]{16})\s*$")


def run_dilato(build, csv, cfg, steps):
    exe = os.path.join(build, "bench", "throughput")
    out, wall, share = timed([exe, csv, cfg, "--steps", str(steps), "--reps", "1"])
    res = {"cpu_share": share, "header": out.splitlines()[0] if out else ""}
    for line in out.splitlines():
        m = DL_ROW.match(line)
        if m:
            t = int(m.group(2))
            res[t] = {"psps": float(m.group(3)), "z": float(m.group(4)), "hash": m.group(5)}
    if 1 not in res or 2 not in res:
        sys.stderr.write(out)
        die("could not parse bench/throughput output")
    res["identical"] = "bit-identical: yes" in out
    return res


LMP_KV = re.compile(r"(\w+)=(\S+)")


def run_lammps(ranks, steps):
    sh = os.path.join(HERE, "lammps", "run_lammps.sh")
    out, _, _ = timed([sh, "--ranks", str(ranks), "--steps", str(steps), "--reps", "1"])
    for line in out.splitlines():
        if line.startswith("lammps rep="):
            kv = dict(LMP_KV.findall(line))
            return {k: (float(v) if re.match(r"^[-+0-9.eE]+$", v) else v) for k, v in kv.items()}
    sys.stderr.write(out)
    die("could not parse run_lammps.sh output")


def rnd(x, q=1000):
    return max(q, int(round(x / q)) * q)


def summary(say, D, L, zd, zl, identical, cpu_l1, short):
    """Medians, ratios and paper-run estimates of the measured repetitions."""
    md = {t: statistics.median(D[t]) for t in (1, 2)}
    ml = {t: statistics.median(L[t]) for t in (1, 2)}
    say()
    say(f"# medians of {len(D[1])} dilato / {len(L[1])} + {len(L[2])} LAMMPS repetitions (particle-steps per "
        f"second) and the paper run (7500 x 75000 x 1000 = {PAPER_PSTEPS:.4g} particle-steps) they imply:")
    say(f"{'threads/ranks':<14} {'dilato':>11} {'LAMMPS':>11} {'dilato/LAMMPS':>14} {'paper run dilato':>17} {'paper run LAMMPS':>17}")
    for t in (1, 2):
        say(f"{t:<14} {md[t]:>11.4g} {ml[t]:>11.4g} {md[t] / ml[t]:>14.2f} {PAPER_PSTEPS / md[t] / 3600:>15.1f} h "
            f"{PAPER_PSTEPS / ml[t] / 3600:>15.1f} h")
    say(f"ratio per core (1 thread vs 1 rank): {md[1] / ml[1]:.2f}")
    say(f"ratio at 2 threads (2 threads vs 2 ranks): {md[2] / ml[2]:.2f}")
    # paired: within one repetition the two programs ran back to back, so their ratio is
    # less sensitive to the slow and fast phases of a shared host than the ratio of medians
    for t, what in ((1, "per core"), (2, "at 2 threads")):
        pr = [d / l for d, l in zip(D[t], L[t])]
        if pr:
            say(f"paired ratio {what} (median over repetitions of dilato/LAMMPS in the same repetition): "
                f"{statistics.median(pr):.2f} (range {min(pr):.2f}-{max(pr):.2f})")
    ident = ("yes in every row (a run whose states differ stops run_peer: throughput exits 1)"
             if identical is None else ("yes" if identical else "NO"))
    say(f"dilato speed-up 2/1 threads: {md[2] / md[1]:.2f}; LAMMPS 2/1 ranks: {ml[2] / ml[1]:.2f}; "
        f"dilato 1- and 2-thread states bit-identical: {ident}")
    say(f"packings: dilato z = {zd:.3f} (grain-grain + wall contacts per grain, end of segment); "
        f"LAMMPS z_pair + z_wall = {zl:.3f} (end of segment)")
    say(f"# LAMMPS' own CPU share on 1 rank: {', '.join(f'{c:.0f}' for c in cpu_l1)} % "
        "(100 = a whole core; dilato's cpu% column spans its 1- and 2-thread segments)")
    if short:
        say(f"# WARNING: {short} timed segment(s) lasted less than 10 s")


ROW = re.compile(r"^(\d+)\s+(dilato|lammps)\s+([12])\s+(\d+)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)")


def summarize_file(path):
    """--summarize: the summary of the repetition rows of a (possibly stopped) run's output."""
    D, L, cpu_l1, short, zd, zl, loads = {1: [], 2: []}, {1: [], 2: []}, [], 0, None, None, []
    for line in open(path):
        m = ROW.match(line)
        if not m:
            continue
        prog, t, sec, psps, z, cpu, ld = m.group(2), int(m.group(3)), float(m.group(5)), float(m.group(6)), \
            float(m.group(7)), float(m.group(8)), float(m.group(9))
        short += sec < 10
        loads.append(ld)
        if prog == "dilato":
            D[t].append(psps)
            zd = z
        else:
            L[t].append(psps)
            zl = z
            if t == 1:
                cpu_l1.append(cpu)
    if not all(D.values()) or not all(L.values()):
        die(f"{path}: needs at least one dilato and one LAMMPS row at 1 and 2 threads")
    say = lambda s="": print(s, flush=True)
    say(f"# summary of the repetition rows of {path}")
    summary(say, D, L, zd, zl, None, cpu_l1, short)
    say(f"# load average (1 min) at the rows: {min(loads):.2f} .. {max(loads):.2f} on {os.cpu_count()} CPUs")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build-bench"))
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--target", type=float, default=12.0, help="seconds per timed segment (>= 10)")
    ap.add_argument("--out", default=None, help="also write the report to this file")
    ap.add_argument("--packing-only", action="store_true",
                    help="make (or check) bench/cache/paper.csv, print its path and exit")
    ap.add_argument("--summarize", metavar="FILE", default=None,
                    help="print the summary of the repetition rows in FILE (a stopped run's output) and exit")
    a = ap.parse_args()
    if a.summarize:
        return summarize_file(a.summarize)
    if a.target < 10:
        die("--target must be >= 10 s")
    build = os.path.abspath(a.build)
    for exe in ("throughput", "make_packing"):
        if not os.access(os.path.join(build, "bench", exe), os.X_OK):
            die(f"{build}/bench/{exe} missing: cmake --build {build} --target bench_{exe}")
    lines = []

    def say(s=""):
        print(s, flush=True)
        lines.append(s)

    csv, cfg = ensure_packing(build, os.path.join(HERE, "cache"))
    if a.packing_only:
        print(csv)
        return 0
    if not os.path.exists(os.path.join(HERE, "lammps", "cache", "settled.restart")):
        log("LAMMPS deposits its packing first (one rank, a few minutes) ...")
        subprocess.run([os.path.join(HERE, "lammps", "run_lammps.sh"), "--deposit-only"], check=True)

    commit_file = os.path.join(os.path.dirname(build), "build-bench-src", "COMMIT")
    try:
        head = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short=12", "HEAD"],
                              stdout=subprocess.PIPE, text=True).stdout.strip()
    except OSError:
        head = "unknown"
    model = "?"
    for l in subprocess.run(["lscpu"], stdout=subprocess.PIPE, text=True).stdout.splitlines():
        if l.startswith("Model name:"):
            model = l.split(":", 1)[1].strip()
    lver = subprocess.run(["lmp", "-h"], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                          text=True).stdout.splitlines()
    lver = next((l.strip() for l in lver if "Simulator - " in l), "?")
    lver = "LAMMPS " + lver.split("Simulator - ", 1)[-1] if lver != "?" else "LAMMPS (version ?)"

    t_start = time.time()
    c0 = cpu_times()
    l0 = loadavg()
    say(f"# run_peer: dilato vs LAMMPS, paper scene (N = {N}, L = 30, all paper effects), side by side")
    say(f"# date {datetime.datetime.now().astimezone().isoformat(timespec='seconds')}, host {socket.gethostname()}, "
        f"{model}, {os.cpu_count()} CPUs, {platform.system()} {platform.release()}")
    say(f"# repository HEAD {head}; build {build}"
        + (f" (sources frozen at {open(commit_file).read().strip()[:12]})" if os.path.exists(commit_file) else ""))
    say(f"# {lver}; dilato packing {os.path.relpath(csv, ROOT)}; LAMMPS packing bench/lammps/cache/settled.restart")
    say(f"# load average at start {l0:.2f}")

    log("calibrating segment lengths ...")
    cal = run_dilato(build, csv, cfg, 2000)
    say(f"# {cal['header'].lstrip('# ')}")
    fastest = max(cal[1]["psps"], cal[2]["psps"])
    dsteps = rnd(a.target * fastest / N)
    lsteps = {}
    for r in (1, 2):
        c = run_lammps(r, 1000)
        lsteps[r] = rnd(a.target * c["psps"] / N, 500)
    say(f"# timed steps per segment: dilato {dsteps} (both thread counts), LAMMPS {lsteps[1]} (1 rank), "
        f"{lsteps[2]} (2 ranks); target {a.target:g} s; {a.reps} repetitions, programs alternating")
    say()
    say(f"{'rep':<4} {'program':<8} {'thr':<4} {'steps':>7} {'seconds':>8} {'p-steps/s':>11} {'z':>6} {'cpu%':>6} {'load1':>6}")

    D = {1: [], 2: []}
    L = {1: [], 2: []}
    zd, zl, identical, short = None, None, True, 0
    cpu_l1 = []
    for k in range(1, a.reps + 1):
        order = ["d", "l1", "l2"] if k % 2 else ["l2", "l1", "d"]
        for what in order:
            ld = loadavg()
            if what == "d":
                r = run_dilato(build, csv, cfg, dsteps)
                identical &= r["identical"]
                for t in (1, 2):
                    sec = dsteps * N / r[t]["psps"]
                    short += sec < 10
                    D[t].append(r[t]["psps"])
                    zd = r[t]["z"]
                    say(f"{k:<4} {'dilato':<8} {t:<4} {dsteps:>7} {sec:>8.1f} {r[t]['psps']:>11.4g} {r[t]['z']:>6.3f} "
                        f"{r['cpu_share']:>6.0f} {ld:>6.2f}")
            else:
                ranks = int(what[1])
                r = run_lammps(ranks, lsteps[ranks])
                short += r["loop_s"] < 10
                L[ranks].append(r["psps"])
                if ranks == 1:
                    cpu_l1.append(r["cpu_pct"])
                zl = (r["z_pair"], r["z_wall"])
                say(f"{k:<4} {'lammps':<8} {ranks:<4} {lsteps[ranks]:>7} {r['loop_s']:>8.1f} {r['psps']:>11.4g} "
                    f"{r['z_pair'] + r['z_wall']:>6.3f} {r['cpu_pct']:>6.0f} {ld:>6.2f}")
    c1 = cpu_times()
    l1 = loadavg()
    busy = 100.0 * (1.0 - (c1[1] - c0[1]) / max(1, c1[0] - c0[0]))
    summary(say, D, L, zd, zl[0] + zl[1], identical, cpu_l1, short)
    say(f"# load average {l0:.2f} at start, {l1:.2f} at end; machine-wide CPU busy {busy:.0f} % of "
        f"{os.cpu_count()} cores over {time.time() - t_start:.0f} s (this benchmark uses 1-2 of them)")
    if l0 > 0.5 or min(cpu_l1) < 90:
        say("# the machine was shared with other work during this run: absolute figures are "
            "pessimistic for both programs; the ratios are side-by-side medians")
    if a.out:
        with open(a.out, "w") as f:
            f.write("\n".join(lines) + "\n")
    return 0 if identical else 1


if __name__ == "__main__":
    sys.exit(main())
