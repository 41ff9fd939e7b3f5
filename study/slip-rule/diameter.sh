#!/bin/sh
# diameter.sh RUNS_DIR BUILD_DIR OUT — claim 14 (D ∝ d) by size class, on the decisive13 set.
#
# Protocol (fixed before the per-class numbers were looked at): the paper varies no grain size,
# so the one test inside a run is the polydisperse packing itself. The grains of each run are
# split by rest diameter into the thirds of the uniform law [0.8, 1.2) d: [0.8, 0.9333),
# [0.9333, 1.0667), [1.0667, 1.2) (mean diameters 0.8667, 1.0, 1.1333 d). For each class,
# dilato-msd --diameters gives D per band of 20 d (the long-lag fit tau = 10-40 cycles over
# cycles 20-100, the windows of a 100-cycle run, --skip 20), rattlers set apart as always.
# Per band and run: the slope b of log D against log d over the three classes (D ∝ d gives
# b = 1; the same D for every size b = 0), kept only when the three D are resolved
# (D_resolved = 1). Table OUT/diameter.tsv: run, rule, band, h, D per class, b; then
# OUT/diameter_summary.tsv: per rule, the bands below 0.8 H, the mean of b over packings with
# its standard error (the scatter of the per-packing means over sqrt(packings)).
# The runs: decisive13.sweep (3 Delta T_c x 13/3 = 13 Delta T_c; p000, p001, p003 "cut",
# seeds 1-3; p002, p004 "never", seeds 2-3), 100 cycles, dt = t_c/50, S = 25000.
set -e
runs=${1:?usage: diameter.sh RUNS_DIR BUILD_DIR OUT}; build=${2:?}; out=${3:?}
mkdir -p "$out"
classes="0.8:0.9333 0.9333:1.0667 1.0667:1.2"
t="$out/diameter.tsv"
printf 'run\trule\tslice\th_d\tD_small\tD_mid\tD_large\tresolved\tslope\n' > "$t"
for p in p000 p001 p002 p003 p004; do
  s="$runs/decisive13/points/$p/series.h5"
  rule=$(sed -n 's/^ *slip = "\(.*\)";.*/\1/p' "$runs/decisive13/points/$p/scene.cfg" | head -1)
  [ -n "$rule" ] || rule=$(awk -F'\t' -v p=$p '$1 == p { print $5 }' "$runs/decisive13/index.tsv")
  k=0
  for c in $classes; do
    k=$((k + 1))
    "$build/dilato-msd" --out "$out/$p-$k" --no-plot --skip 20 --slice 20 --long 10:40 --diameters "$c" "$s" \
      > "$out/$p-$k.log" 2>&1 || { cat "$out/$p-$k.log" >&2; exit 1; }
  done
  # join the three classes' fits by slice; the slope of log D on log d by least squares
  awk -F'\t' -v run=$p -v rule="$rule" 'FNR == 1 { f++; for (i = 1; i <= NF; i++) c[$i] = i; next }
    { D[$(c["slice"]), f] = $(c["D_d2_per_frame"]); R[$(c["slice"]), f] = $(c["D_resolved"]); H[$(c["slice"])] = $(c["h_d"])
      if ($(c["slice"]) > m) m = $(c["slice"]) }
    END { d[1] = 0.86667; d[2] = 1.0; d[3] = 1.13333
      for (k = 0; k <= m; k++) { ok = R[k, 1] == 1 && R[k, 2] == 1 && R[k, 3] == 1 && D[k, 1] > 0 && D[k, 2] > 0 && D[k, 3] > 0
        b = "nan"
        if (ok) { sx = sy = sxx = sxy = 0
          for (j = 1; j <= 3; j++) { x = log(d[j]); y = log(D[k, j]); sx += x; sy += y; sxx += x * x; sxy += x * y }
          b = sprintf("%.4g", (3 * sxy - sx * sy) / (3 * sxx - sx * sx)) }
        printf "%s\t%s\t%d\t%g\t%s\t%s\t%s\t%d\t%s\n", run, rule, k, H[k], D[k, 1], D[k, 2], D[k, 3], ok, b } }' \
    "$out/$p-1/msd_fits.tsv" "$out/$p-2/msd_fits.tsv" "$out/$p-3/msd_fits.tsv" >> "$t"
done
# per rule: bands below 0.8 H (H from the deepest slice with grains: 13 bands of 20 d in 244 d)
awk -F'\t' 'NR > 1 && $9 != "nan" && $4 < 0.8 * 244 { s[$2, $1] += $9; n[$2, $1]++; runs[$2, $1] = 1; rules[$2] = 1 }
  END { printf "rule\tpackings\tbands_per_packing\tmean_slope\tse\n"
    for (r in rules) { k = 0; m = 0; q = 0; nb = 0
      for (key in runs) { split(key, a, SUBSEP); if (a[1] != r) continue; v = s[key] / n[key]; k++; m += v; q += v * v; nb += n[key] }
      mean = m / k; se = k > 1 ? sqrt((q / k - mean * mean) * k / (k - 1) / k) : "nan"
      printf "%s\t%d\t%.3g\t%.3g\t%s\n", r, k, nb / k, mean, se } }' "$t" > "$out/diameter_summary.tsv"
cat "$out/diameter_summary.tsv"
