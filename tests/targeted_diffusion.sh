#!/bin/sh
# targeted_diffusion.sh SOURCE WORK — study/paper-scale/targeted/diffusion.sh on
# synthetic msd_fits.tsv tables that obey the paper's master curve exactly,
# D = (h ΔT / L)^4 k_n d / σ_yy with a Janssen σ_yy: the script must find D ∝ h^4 where
# σ_yy has saturated, D ∝ ΔT^4 at every band, and a slope 1 of D σ_yy against the
# abscissa; and a bad argument must name what is wrong. Skipped (77) without numpy.
. "$(dirname "$0")/lib.sh"
src=$1 work=$2
py=$(dl_python numpy) || dl_skip "no numpy"
dl_workdir "$work"
"$py" - <<'PY'
import math
L, kn = 30.0, 1e5
with open("msd_fits.tsv", "w") as t:
    t.write("run\tamplitude\twidth_d\tslice\th_d\tngrains\talpha1\talpha1_err\talpha2\talpha2_err\t"
            "D_d2_per_frame\tD_err\tplateau_d2\tsigma_yy\tx_scaled\tD_sigma\tD_resolved\t"
            "nrattlers\trattler_msd_lag1_d2\tmsd_lag1_d2\n")
    for run, a in (("lo", 1e-3), ("hi", 4e-3)):
        for i in range(240):
            h = i + 0.5
            sig = 900.0 * (1.0 - math.exp(-(244.0 - h) / 90.0)) + 1e-3   # saturated below ~100 d
            x = (h * a / L) ** 4 * kn
            D = x / sig
            res = 0 if i == 7 else 1       # one unresolved slice, left out
            t.write("%s\t%g\t30\t%d\t%g\t30\t0.5\t0\t1\t0\t%.17g\t0\t0\t%.17g\t%.17g\t%.17g\t%d\t0\tnan\t0\n"
                    % (run, a, i, h, D, sig, x, D * sig, res))
PY
sh "$src/study/paper-scale/targeted/diffusion.sh" out lo=msd_fits.tsv:lo hi=msd_fits.tsv:hi > log 2>&1 ||
  { cat log; fail "diffusion.sh failed"; }
"$py" - <<'PY' || fail "diffusion.sh's tables do not follow the master curve (the FAIL line above)"
import csv, sys
rows = list(csv.DictReader(open("out/diffusion.tsv"), delimiter="\t"))
pairs = list(csv.DictReader(open("out/diffusion_pairs.tsv"), delimiter="\t"))
bad = []
for r in rows:
    b, s = float(r["b_D_vs_h_5_100"]), float(r["slope_Dsigma_vs_x"])
    # σ_yy is within 1 % of its plateau only below ~100 d, so b is 4 to a few per cent
    if not 3.8 < b < 4.2: bad.append("%s: b = %g, not 4" % (r["label"], b))
    if abs(s - 1) > 1e-6: bad.append("%s: slope = %g, not 1" % (r["label"], s))
    if r["resolved"] != "239": bad.append("%s: %s resolved slices, not 239" % (r["label"], r["resolved"]))
if len(pairs) != 6: bad.append("%d pair rows, not 6" % len(pairs))
for p in pairs:
    if abs(float(p["n_D_vs_dT"]) - 4) > 0.01: bad.append("h %s: n = %s, not 4" % (p["h_d"], p["n_D_vs_dT"]))
sl = [l.split("\t") for l in open("out/diffusion_slices.tsv") if l.strip() and not l.startswith("#")]
for lab in ("lo", "hi"):
    n = sum(1 for f in sl if f[0] == lab)
    if n != 239: bad.append("diffusion_slices.tsv: %d rows of %s, not 239" % (n, lab))
if bad:
    print("FAIL: " + "; ".join(bad)); sys.exit(1)
PY
if command -v gnuplot > /dev/null 2>&1; then
  [ -s out/diffusion.png ] || { cat log; fail "gnuplot is here but no diffusion.png"; }
fi
# bad input: a missing file and a run that is not in the table are named
d="$src/study/paper-scale/targeted/diffusion.sh"
sh "$d" out2 x=nothere.tsv:lo 2> err && fail "a missing table was accepted"
grep -q "nothere.tsv" err || { cat err; fail "the message does not name the file"; }
sh "$d" out2 x=msd_fits.tsv:mid 2> err && fail "an absent run was accepted"
grep -q "no rows of run 'mid'" err || { cat err; fail "the message does not name the run"; }
sh "$d" out2 msd_fits.tsv 2> err && fail "a spec without LABEL= was accepted"
grep -q "is not LABEL=MSD_FITS.tsv:RUN" err || { cat err; fail "no usage message"; }
echo "targeted_diffusion: ok"
