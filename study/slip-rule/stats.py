#!/usr/bin/python3
"""stats.py RESULTS — the statistics of the slip-rule study over packings (README.md).

Reads the tables analyse.sh wrote per point (RESULTS/<sweep>/<point>/: scene.cfg,
compaction_<point>.tsv, observables_summary.tsv, msd_<point>.tsv) and writes
  RESULTS/points.tsv       one row per point: sweep, point, rule, amplitude, dt, S,
                           packing seed, cycles, the figures of merit of README.md;
  RESULTS/accuracy.tsv     the accuracy comparison of accuracy.sweep;
  RESULTS/decisive.tsv     per rule and amplitude: mean and standard error over the
                           packings (sample sd / sqrt(n)), and the paired difference
                           never - cut per packing with its standard error;
  RESULTS/verdicts.tsv     the verdict rule of README.md applied per rule and amplitude;
  RESULTS/readings.tsv     the other readings (readings-cut.sweep), one run each, against
                           the reference run, with the verdict rule of README.md "The
                           other readings";
  RESULTS/families.tsv     the families at 3 Delta T_c (families.sweep): a row per run;
  RESULTS/families_verdicts.tsv  per family and rule, mean +- standard error over the
                           packings and the decisive set's verdict rule.
Only numpy (Debian's python3-numpy) is used."""
import math
import os
import re
import sys

import numpy as np

FOM = ["dphi_100", "dphi_200", "late_dphi", "ke_median", "msd1_bulk", "dphi_end", "late_q"]


def scene_value(text, key):
    """A value of a libconfig scene written by `dilato sweep` (key = value; inside groups)."""
    group, name = key.split(".") if "." in key else ("", key)
    m = re.search(r"\b%s\s*[:=]\s*\{(.*?)\};" % group, text, re.S) if group else None
    body = m.group(1) if m else text
    m = re.search(r"\b%s\s*=\s*(\"[^\"]*\"|[^;]+);" % name, body)
    return m.group(1).strip().strip('"') if m else None


def read_tsv(path):
    with open(path) as f:
        rows = [l.rstrip("\n").split("\t") for l in f if l.strip()]
    return rows[0], rows[1:]


def point_row(sweep, d):
    name = os.path.basename(d)
    text = open(os.path.join(d, "scene.cfg")).read()
    rule = scene_value(text, "contact.slip") or "cut"
    amp = float(scene_value(text, "cycling.amplitude"))
    dt = float(scene_value(text, "integration.dt"))
    S = int(scene_value(text, "cycling.steps_per_cycle"))
    eta = float(scene_value(text, "contact.eta") or 100.0)
    src = scene_value(text, "grains.from") or ""
    # the packing's seed from its deposition point: deposit.sweep p000-p002 are seeds 1-3,
    # families-deposit.sweep p000, p002, p003 are seeds 1, 2, 3 (p001 is k_n 1e4)
    seeds = {"p000": 1, "p002": 2, "p003": 3} if "/fdeposit/" in src else {"p000": 1, "p001": 2, "p002": 3}
    seed = seeds.get(os.path.basename(src.rstrip("/")), -1)
    h, rows = read_tsv(os.path.join(d, "compaction_%s.tsv" % name))
    cyc = np.array([float(r[h.index("cycle")]) for r in rows])
    phi = np.array([float(r[h.index("phi")]) for r in rows])

    def at(c):
        k = np.where(cyc == c)[0]
        return phi[k[0]] - phi[0] if len(k) else float("nan")

    last = int(cyc[-1])
    row = {"sweep": sweep, "point": name, "rule": rule, "amplitude": amp, "dt": dt, "S": S, "eta": eta,
           "seed": seed, "cycles": last, "dphi_100": at(100), "dphi_200": at(200)}
    row["late_dphi"] = at(200) - at(150) if last >= 200 else float("nan")
    # the run's own end and last quarter (the readings and the families)
    row["phi0"] = float(phi[0])
    row["dphi_end"] = at(last)
    row["late_q"] = at(last) - at(last * 3 // 4)
    row["gravity"] = float(scene_value(text, "gravity") or 9.81)
    row["kn"] = float(scene_value(text, "contact.kn") or 1e5)
    row["kt"] = float(scene_value(text, "contact.kt") or 3.3e4)
    row["mu"] = float(scene_value(text, "contact.mu") or 0.3)
    row["source"] = src.split("/runs/")[-1] if "/runs/" in src else src.replace("../runs/", "")
    h, rows = read_tsv(os.path.join(d, "observables_summary.tsv"))
    row["ke_median"] = float(rows[0][h.index("ke_median")])
    row["window"] = "%s-%s" % (rows[0][h.index("from")], rows[0][h.index("to")])
    # MSD at lag 1 cycle, mean over the bulk slices whose centre lies in [10, 200] d
    row["msd1_bulk"] = float("nan")
    mp = os.path.join(d, "msd_%s.tsv" % name)
    if os.path.exists(mp):
        h, rows = read_tsv(mp)
        one = [r for r in rows if r and r[0] not in ("",) and abs(float(r[0]) - 1.0) < 1e-9]
        if one:
            vals = []
            for k, col in enumerate(h[1:], start=1):
                m = re.search(r"([0-9]+(\.[0-9]+)?)", col)
                if m and 10.0 <= float(m.group(1)) <= 200.0 and one[0][k] not in ("", "nan", "NaN"):
                    vals.append(float(one[0][k]))
            if vals:
                row["msd1_bulk"] = float(np.mean(vals))
    return row


def mean_se(v):
    v = np.array([x for x in v if not math.isnan(x)])
    if len(v) == 0:
        return float("nan"), float("nan"), 0
    se = float(np.std(v, ddof=1) / math.sqrt(len(v))) if len(v) > 1 else float("nan")
    return float(np.mean(v)), se, len(v)


def packing_verdict(late, msd):
    """The decisive set's verdict rule (README.md) on the late compactions of the packings
    and the mean bulk MSD: "arrests", "flows" or "cannot tell"."""
    mu, se, _ = mean_se(late)
    if abs(mu) < 2 * se and (math.isnan(msd) or msd < 1e-6):
        return "arrests"
    if all(x > 2 * se for x in late):
        return "flows"
    return "cannot tell"


def fmt(x):
    return "nan" if isinstance(x, float) and math.isnan(x) else ("%.4g" % x if isinstance(x, float) else str(x))


def main():
    res = sys.argv[1]
    rows = []
    for sweep in ("accuracy", "decisive", "decisive13", "readings", "rcut", "rkt", "families"):
        sd = os.path.join(res, sweep)
        if not os.path.isdir(sd):
            continue
        for p in sorted(os.listdir(sd)):
            d = os.path.join(sd, p)
            if os.path.exists(os.path.join(d, "compaction_%s.tsv" % p)):
                rows.append(point_row(sweep, d))
    cols = ["sweep", "point", "rule", "amplitude", "dt", "S", "eta", "seed", "cycles", "window"] + FOM + \
        ["phi0", "dphi_end", "late_q", "gravity", "kn", "kt", "mu", "source"]
    with open(os.path.join(res, "points.tsv"), "w") as f:
        f.write("\t".join(cols) + "\n")
        for r in rows:
            f.write("\t".join(fmt(r[c]) for c in cols) + "\n")
    # accuracy: dphi(100) at the two settings, per amplitude
    acc = [r for r in rows if r["sweep"] == "accuracy"]
    with open(os.path.join(res, "accuracy.tsv"), "w") as f:
        f.write("rule\tamplitude\tdphi100_tc50_S25000\tdphi100_tc20_S10000\tdifference\n")
        for a in sorted({r["amplitude"] for r in acc}):
            fine = [r["dphi_100"] for r in acc if r["amplitude"] == a and r["S"] == 25000]
            cheap = [r["dphi_100"] for r in acc if r["amplitude"] == a and r["S"] == 10000]
            if fine and cheap:
                f.write("never\t%s\t%s\t%s\t%s\n" % (fmt(a), fmt(fine[0]), fmt(cheap[0]), fmt(cheap[0] - fine[0])))
    # decisive: per rule and amplitude over packings; paired never - cut
    dec = [r for r in rows if r["sweep"] == "decisive"]
    with open(os.path.join(res, "decisive.tsv"), "w") as f:
        f.write("amplitude\trule\tpackings\t" + "\t".join("%s_mean\t%s_se" % (m, m) for m in FOM) + "\n")
        for a in sorted({r["amplitude"] for r in dec}):
            for rule in ("cut", "never"):
                g = [r for r in dec if r["amplitude"] == a and r["rule"] == rule]
                if not g:
                    continue
                out = [fmt(a), rule, str(len(g))]
                for m in FOM:
                    mu, se, _ = mean_se([r[m] for r in g])
                    out += [fmt(mu), fmt(se)]
                f.write("\t".join(out) + "\n")
            pairs = []
            for s in sorted({r["seed"] for r in dec if r["amplitude"] == a}):
                c = [r for r in dec if r["amplitude"] == a and r["seed"] == s and r["rule"] == "cut"]
                n = [r for r in dec if r["amplitude"] == a and r["seed"] == s and r["rule"] == "never"]
                if c and n:
                    pairs.append((c[0], n[0]))
            if pairs:
                out = [fmt(a), "never-cut", str(len(pairs))]
                for m in FOM:
                    mu, se, _ = mean_se([n[m] - c[m] for c, n in pairs])
                    out += [fmt(mu), fmt(se)]
                f.write("\t".join(out) + "\n")
    # 13 dT_c, 100 cycles: decisive13 and accuracy p001 (never, seed 1, the same setting)
    d13 = [r for r in rows if r["sweep"] == "decisive13" or
           (r["sweep"] == "accuracy" and r["amplitude"] == 2.5e-3 and r["S"] == 25000)]
    if d13:
        with open(os.path.join(res, "decisive13.tsv"), "w") as f:
            f.write("amplitude\trule\tpackings\tdphi_100_mean\tdphi_100_se\tke_median_mean\tke_median_se\t"
                    "msd1_bulk_mean\tmsd1_bulk_se\n")
            for rule in ("cut", "never"):
                g = [r for r in d13 if r["rule"] == rule]
                if not g:
                    continue
                out = ["2.5e-3", rule, str(len(g))]
                for m in ("dphi_100", "ke_median", "msd1_bulk"):
                    mu, se, _ = mean_se([r[m] for r in g])
                    out += [fmt(mu), fmt(se)]
                f.write("\t".join(out) + "\n")
            pairs = [(c, n) for c in d13 for n in d13 if c["rule"] == "cut" and n["rule"] == "never" and c["seed"] == n["seed"]]
            if pairs:
                out = ["2.5e-3", "never-cut", str(len(pairs))]
                for m in ("dphi_100", "ke_median", "msd1_bulk"):
                    mu, se, _ = mean_se([n[m] - c[m] for c, n in pairs])
                    out += [fmt(mu), fmt(se)]
                f.write("\t".join(out) + "\n")
    # the verdict rule of README.md
    with open(os.path.join(res, "verdicts.tsv"), "w") as f:
        # the window: the last quarter of the run (150-200 at 200 cycles, 300-400 at 400: README.md,
        # "Beyond 200 cycles"), the same for every packing of a row
        f.write("amplitude\trule\tpackings\tcycles\twindow\tlate_dphi_mean\tlate_dphi_se\tmsd1_bulk_mean\t"
                "ke_median_mean\tverdict\n")
        for a in sorted({r["amplitude"] for r in dec}):
            for rule in ("cut", "never"):
                g = [r for r in dec if r["amplitude"] == a and r["rule"] == rule and r["cycles"] >= 200]
                if len(g) < 2:
                    continue
                N = min(r["cycles"] for r in g)
                if any(r["cycles"] != N for r in g):
                    continue  # packings at different lengths: no verdict until they are level
                late = [r["late_q"] for r in g]
                mu, se, n = mean_se(late)
                msd, _, _ = mean_se([r["msd1_bulk"] for r in g])
                ke, _, _ = mean_se([r["ke_median"] for r in g])
                v = packing_verdict(late, msd)
                f.write("\t".join([fmt(a), rule, str(n), str(N), "%d-%d" % (N * 3 // 4, N), fmt(mu), fmt(se),
                                    fmt(msd), fmt(ke), v]) + "\n")
    # the energy windows: per cycle means over the window of each point
    ed = os.path.join(res, "energy")
    if os.path.isdir(ed):
        with open(os.path.join(res, "energy.tsv"), "w") as f:
            f.write("point\trule\tamplitude\tsource\tcycles\tW_drive\tD_damp\tW_t_pairs\tW_t_walls\t"
                    "D_fric_pairs\tD_fric_walls\tdKE\tresidual_over_W_drive\tfriction_over_drive\tke_median\n")
            for p in sorted(os.listdir(ed)):
                d = os.path.join(ed, p)
                tp = os.path.join(d, "energy_%s.tsv" % p)
                if not os.path.exists(tp):
                    continue
                text = open(os.path.join(d, "scene.cfg")).read()
                rule = scene_value(text, "contact.slip") or "cut"
                amp = float(scene_value(text, "cycling.amplitude"))
                src = (scene_value(text, "grains.from") or "").split("/runs/")[-1]
                lines = [l.rstrip("\n").split("\t") for l in open(tp) if l.strip() and not l.startswith("#")]
                h = lines[0]
                summ = [l for l in lines if l[0].startswith("summary")]
                erows = [l for l in lines[1:] if not l[0].startswith("summary")]
                n = len(erows)
                val = lambda c: sum(float(r[h.index(c)]) for r in erows) / n
                wd = val("W_drive")
                res_ = sum(float(r[h.index("residual")]) for r in erows) / sum(float(r[h.index("W_drive")]) for r in erows)
                wt = val("W_t_pairs") + val("W_t_walls")
                ke = float("nan")
                os_ = os.path.join(d, "observables_summary.tsv")
                if os.path.exists(os_):
                    hh, rr = read_tsv(os_)
                    ke = float(rr[0][hh.index("ke_median")])
                f.write("\t".join([p, rule, fmt(amp), src, "%s-%s" % (erows[0][0], int(erows[-1][0]) + 1)] +
                                   [fmt(val(c)) for c in ("W_drive", "D_damp", "W_t_pairs", "W_t_walls",
                                                          "D_fric_pairs", "D_fric_walls", "dKE")] +
                                   [fmt(res_), fmt(wt / wd), fmt(ke)]) + "\n")
    # the other readings: one run each against the reference (p000), README.md's rule
    labels = {"p000": "reference (seed 1, drag 3)", "p001": "g = 1", "p002": "less relaxed (drag off at KE 1e-4)",
              "p003": "looser (settling drag 30)", "p004": "Delta T = 0 control"}
    # readings-kt.sweep (k_t ∝ r_eff/R) joins them, its points named rkt/pNNN
    ktlabels = {"p000": "k_t ∝ r_eff/R, own packing", "p001": "k_t ∝ r_eff/R, reference packing"}
    rc = [r for r in rows if r["sweep"] == "rcut"] + [r for r in rows if r["sweep"] == "rkt"]
    if rc:
        with open(os.path.join(res, "readings.tsv"), "w") as f:
            f.write("point\treading\tgravity\tamplitude\tS\tcycles\twindow\tphi0\tdphi_end\tlate_q\tke_median\t"
                    "msd1_bulk\thot_mean_disp_d\thot_nhot\thot_h_d\thot_nn_ratio\tverdict\n")
            for r in rc:
                late, msd = r["late_q"], r["msd1_bulk"]
                if late > 1e-4 and msd > 1e-6:
                    v = "flows"
                elif abs(late) < 2e-5 and (math.isnan(msd) or msd < 1e-8):
                    v = "arrests"
                else:
                    v = "cannot tell"
                if r["amplitude"] == 0.0:
                    v = "control"
                # hot spots over the window: medians over its windows of the mean displacement,
                # the hot grains' count, their mean height and their clustering (nn ratio)
                hs = [float("nan")] * 4
                hp = os.path.join(res, r["sweep"], r["point"], "hotspots_%s.tsv" % r["point"])
                if os.path.exists(hp):
                    hh, hr = read_tsv(hp)
                    cols = ("mean_disp_d", "nhot", "mean_hot_h_d", "nn_ratio")
                    hs = [float(np.nanmedian([float(x[hh.index(c)]) for x in hr])) for c in cols]
                kt = r["sweep"] == "rkt"
                f.write("\t".join([("rkt/" if kt else "") + r["point"],
                                   (ktlabels if kt else labels).get(r["point"], "?"), fmt(r["gravity"]), fmt(r["amplitude"]),
                                   str(r["S"]), str(r["cycles"]), r["window"], "%.6f" % r["phi0"], fmt(r["dphi_end"]),
                                   fmt(late), fmt(r["ke_median"]), fmt(msd)] + [fmt(x) for x in hs] + [v]) + "\n")
    # the families at 3 Delta T_c: a row per run (family, rule, packing), then per family and
    # rule the mean and standard error over its packings with the decisive set's verdict rule
    # (README.md, "The family at three packings"), and never / cut of the kinetic energy
    fa = [r for r in rows if r["sweep"] == "families"]
    if fa:
        fams = []
        for r in fa:
            k = (r["kn"], r["kt"], r["mu"])
            if k not in fams:
                fams.append(k)
        runs_of = lambda k, rule: [x for x in fa if (x["kn"], x["kt"], x["mu"]) == k and x["rule"] == rule]
        with open(os.path.join(res, "families.tsv"), "w") as f:
            f.write("family\trule\tpoint\tseed\tamplitude\tS\tcycles\twindow\tphi0\tdphi_end\tlate_q\tke_median\t"
                    "msd1_bulk\tke_never_over_cut\n")
            for k in fams:
                name = "kn %g kt %g mu %g" % k
                for rule in ("cut", "never"):
                    for r in runs_of(k, rule):
                        c = [x for x in runs_of(k, "cut") if x["seed"] == r["seed"]]
                        ratio = (r["ke_median"] / c[0]["ke_median"]
                                 if rule == "never" and c and c[0]["ke_median"] > 0 else float("nan"))
                        f.write("\t".join([name, rule, r["point"], str(r["seed"]), fmt(r["amplitude"]), str(r["S"]),
                                           str(r["cycles"]), r["window"], "%.6f" % r["phi0"], fmt(r["dphi_end"]),
                                           fmt(r["late_q"]), fmt(r["ke_median"]), fmt(r["msd1_bulk"]),
                                           fmt(ratio)]) + "\n")
        with open(os.path.join(res, "families_verdicts.tsv"), "w") as f:
            f.write("family\trule\tpackings\tcycles\twindow\tdphi_end_mean\tdphi_end_se\tlate_dphi_mean\t"
                    "late_dphi_se\tmsd1_bulk_mean\tke_median_mean\tke_median_se\tverdict\n")
            for k in fams:
                name = "kn %g kt %g mu %g" % k
                for rule in ("cut", "never"):
                    g = runs_of(k, rule)
                    if not g:
                        continue
                    N = min(x["cycles"] for x in g)
                    level = all(x["cycles"] == N for x in g)
                    late = [x["late_q"] for x in g]
                    mu, se, n = mean_se(late)
                    dmu, dse, _ = mean_se([x["dphi_end"] for x in g])
                    msd, _, _ = mean_se([x["msd1_bulk"] for x in g])
                    ke, kse, _ = mean_se([x["ke_median"] for x in g])
                    if n < 2 or not level:
                        v = "no verdict (%s)" % ("one packing" if n < 2 else "packings at different lengths")
                    else:
                        v = packing_verdict(late, msd)
                    f.write("\t".join([name, rule, str(n), str(N), "%d-%d" % (N * 3 // 4, N), fmt(dmu), fmt(dse),
                                       fmt(mu), fmt(se), fmt(msd), fmt(ke), fmt(kse), v]) + "\n")
    print("stats.py: %d points (%d accuracy, %d decisive); tables in %s" % (len(rows), len(acc), len(dec), res))


if __name__ == "__main__":
    main()
