#!/bin/sh
# diffusion.sh — targeted analysis of docs/paper-scale.md (claim 11, Fig. 4): how does the
# diffusion coefficient D of `dilato-msd` depend on the height h and on the amplitude ΔT,
# against the paper's master curve D ∝ (h/L)^4 ΔT^4 k_n d / σ_yy? It reads the tables
# `dilato-msd` wrote (msd_fits.tsv: D and σ_yy per slice) and fits, per run:
#   D in bands of height (the median of the resolved slices within ± 10 d of h = 20, 50,
#   100, 150, 200, 230 d), the exponent b of D ∝ h^b over 5 d ≤ h ≤ 100 d (where σ_yy has
#   saturated, so the paper's law says b = 4), and the slope of log(D σ_yy) against
#   log((h ΔT / L)^4 k_n d) over every resolved slice above 5 d (the paper's Fig. 4: 1);
# and, per pair of runs at different amplitudes, the exponent n of D ∝ ΔT^n at each band
# (the paper's law: 4). Which frames a table averaged (its --skip, the part of the run
# after the compaction transient or not) is the caller's choice and goes in its label.
#   study/paper-scale/targeted/diffusion.sh OUT_DIR LABEL=MSD_FITS.tsv:RUN ...
# RUN is the `run` column of that table (dT5e-3, say). Writes OUT/diffusion.tsv (one row
# per run), OUT/diffusion_pairs.tsv (one row per pair and band), OUT/diffusion_slices.tsv
# and OUT/diffusion.gp, drawn by gnuplot when it is here into OUT/diffusion.png (D(h) of
# every run against h^4); seconds.
set -eu
out=${1:?usage: diffusion.sh OUT_DIR LABEL=MSD_FITS.tsv:RUN ...}
shift
[ $# -ge 1 ] || { echo "diffusion.sh: give at least one LABEL=MSD_FITS.tsv:RUN" >&2; exit 2; }
py=""
for c in /usr/bin/python3 python3; do
  "$c" -c "import numpy" 2> /dev/null && { py=$c; break; }
done
[ -n "$py" ] || { echo "diffusion.sh: needs a python3 with numpy (Debian: python3-numpy)" >&2; exit 1; }
mkdir -p "$out"
"$py" - "$out" "$@" <<'PY'
import sys, csv, math, itertools
import numpy as np
out, specs = sys.argv[1], sys.argv[2:]
BANDS = (20, 50, 100, 150, 200, 230)
runs = []
for spec in specs:
    if "=" not in spec or ":" not in spec.split("=", 1)[1]:
        sys.exit("diffusion.sh: '%s' is not LABEL=MSD_FITS.tsv:RUN" % spec)
    label, rest = spec.split("=", 1)
    path, run = rest.rsplit(":", 1)
    try:
        rows = [r for r in csv.DictReader(open(path), delimiter="\t") if r["run"] == run]
    except OSError as e:
        sys.exit("diffusion.sh: %s: %s" % (path, e.strerror))
    except KeyError:
        sys.exit("diffusion.sh: %s: no 'run' column (not a msd_fits.tsv of dilato-msd)" % path)
    if not rows:
        sys.exit("diffusion.sh: %s: no rows of run '%s'" % (path, run))
    res = [r for r in rows if r["D_resolved"] == "1" and float(r["D_d2_per_frame"]) > 0]
    col = lambda k: np.array([float(r[k]) for r in res])
    h, D, x, Ds = col("h_d"), col("D_d2_per_frame"), col("x_scaled"), col("D_sigma")
    band = {}
    for b in BANDS:
        sel = np.abs(h - b) <= 10
        band[b] = float(np.median(D[sel])) if sel.sum() >= 3 else float("nan")
    def slope(u, v, sel):
        if sel.sum() < 5:
            return float("nan"), 0
        return float(np.polyfit(np.log10(u[sel]), np.log10(v[sel]), 1)[0]), int(sel.sum())
    bh, nh = slope(h, D, (h >= 5) & (h <= 100))
    bx, nx = slope(x, Ds, (h >= 5) & (x > 0) & (Ds > 0))
    runs.append(dict(label=label, run=run, amp=float(rows[0]["amplitude"]), nslices=len(rows),
                     nres=len(res), band=band, bh=bh, nh=nh, bx=bx, nx=nx, h=h, D=D))
with open(out + "/diffusion.tsv", "w") as t:
    t.write("label\trun\tamplitude\tslices\tresolved\t" +
            "\t".join("D_h%d" % b for b in BANDS) +
            "\tb_D_vs_h_5_100\tslices_b\tslope_Dsigma_vs_x\tslices_slope\n")
    for r in runs:
        t.write("%s\t%s\t%g\t%d\t%d\t%s\t%.3f\t%d\t%.3f\t%d\n" % (
            r["label"], r["run"], r["amp"], r["nslices"], r["nres"],
            "\t".join("%.3g" % r["band"][b] for b in BANDS), r["bh"], r["nh"], r["bx"], r["nx"]))
with open(out + "/diffusion_pairs.tsv", "w") as t:
    t.write("label_low\tlabel_high\tamp_low\tamp_high\th_d\tD_low\tD_high\tn_D_vs_dT\n")
    for a, b in itertools.combinations(sorted(runs, key=lambda r: r["amp"]), 2):
        if a["amp"] == b["amp"]:
            continue
        for h in BANDS:
            da, db = a["band"][h], b["band"][h]
            n = math.log10(db / da) / math.log10(b["amp"] / a["amp"]) if da > 0 and db > 0 else float("nan")
            t.write("%s\t%s\t%g\t%g\t%d\t%.3g\t%.3g\t%.2f\n" % (a["label"], b["label"], a["amp"], b["amp"], h, da, db, n))
with open(out + "/diffusion_slices.tsv", "w") as t:
    # one gnuplot data block per run (two blank lines between), for diffusion.png
    t.write("# label\th_d\tD_d2_per_frame (resolved slices with D > 0)\n")
    for r in runs:
        t.write("# %s\n" % r["label"])
        for hh, dd in zip(r["h"], r["D"]):
            t.write("%s\t%g\t%.6g\n" % (r["label"], hh, dd))
        t.write("\n\n")
# D(h) of every run on log axes with the paper's h^4 through its D at 50 d as a guide
# (claim 11): the gnuplot script is written always, as the analysis tools do
lt = ('"#7b2cbf"', '"#009e73"', '"#0072b2"', '"#e69f00"', '"#d55e00"', '"#56b4e9"', '"#000000"', '"#cc79a7"')
allD = np.concatenate([r["D"] for r in runs])
with open(out + "/diffusion.gp", "w") as g:
    g.write('set terminal pngcairo size 900,650 font "DejaVu Sans,12" enhanced\n')
    g.write('set output "%s/diffusion.png"\n' % out)
    g.write('set logscale xy; set format y "10^{%L}"; set key left top font ",10"\n')
    # y range: the data's, a decade below its least D (the guides would reach far lower)
    g.write("set yrange [%g:%g]\n" % (10.0 ** int(math.log10(allD.min()) - 1.5),
                                      10.0 ** int(math.log10(allD.max()) + 1.5)))
    g.write("".join("set linetype %d lc rgb %s\n" % (i + 1, c) for i, c in enumerate(lt)))
    g.write('set xlabel "height h [d]"; set ylabel "D [d^2 per cycle]"; set xrange [2:250]\n')
    g.write("set title \"D(h) per slice of 1 d; dashed: the paper's D \u221d h^4 (saturated \u03c3_{yy}), through each run at 50 d\"\n")
    items = []
    for i, r in enumerate(runs):
        items.append('"%s/diffusion_slices.tsv" index %d using 2:3 with points pt 7 ps 0.35 lc %d title "%s"'
                     % (out, i, i + 1, r["label"]))
        if not math.isnan(r["band"][50]):
            items.append("(x >= 5 && x <= 110 ? %.3g * (x / 50.0)**4 : 1/0) with lines dt 2 lc %d notitle"
                         % (r["band"][50], i + 1))
    g.write("plot " + ", ".join(items) + "\n")
print(open(out + "/diffusion.tsv").read(), end="")
PY
command -v gnuplot > /dev/null 2>&1 || { echo "diffusion.sh: no gnuplot: tables and $out/diffusion.gp only"; exit 0; }
gnuplot "$out/diffusion.gp" && echo "diffusion.sh: $out/diffusion.png"
