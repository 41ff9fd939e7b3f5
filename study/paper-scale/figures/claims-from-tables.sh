#!/bin/sh
# claims-from-tables.sh — the figures of merit of docs/paper-scale.md that are computed
# from the committed tables by arithmetic alone (no tool, no series), so that each number
# of the table of claims can be remade:
#   claim 3 (ii): Δφ over cycles 800–1000 of the default runs above ΔT_c against its
#     noise, sd of the 200 per-cycle increments × √200 (compaction_RUN.tsv);
#   claim 9: α1 and α2 per 50 d band, mean ± sd over the band's slices (msd_fits.tsv of
#     cycles 20–1000, of the steady part 400–1000 at 27 ΔT_c and at 53 ΔT_c);
#   claim 13: slope of log10 D against log10 |σ_yy| over the slices above h_c^(σ) with a
#     resolved D (msd_fits.tsv, h_c^(σ) from profile_summary.tsv).
#   usage: study/paper-scale/figures/claims-from-tables.sh [RESULTS_DIR]
#          (default: study/paper-scale/results/paper-scale of this checkout)
set -e
here=$(cd "$(dirname "$0")" && pwd)
R=${1:-$here/../results/paper-scale}
[ -s "$R/compaction_summary.tsv" ] || { echo "claims-from-tables: $R/compaction_summary.tsv not found" >&2; exit 1; }

echo "# claim 3 (ii): run, dphi(800 -> 1000), noise, ratio"
for r in dT5.6e-4 dT1e-3 dT2.5e-3 dT5e-3 dT1e-2; do
  awk -F'\t' -v r="$r" 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
    { n_ = $(c["cycle"]); p[n_] = $(c["phi"]); if (n_ > 800) { d = $(c["phi"]) - prev; s += d; q += d * d; n++ }; prev = $(c["phi"]) }
    END { m = s / n; e = sqrt((q - n * m * m) / (n - 1)) * sqrt(n)
          printf "%s\t%.3g\t%.2g\t%.1f\n", r, p[1000] - p[800], e, (p[1000] - p[800]) / e }' "$R/compaction_$r.tsv"
done

echo "# claim 9: file, run, band [d], slices, alpha1 mean, sd, alpha2 mean, sd"
for f in msd_fits.tsv steady-dT5e-3/msd_fits.tsv dT1e-2/steady/msd_fits.tsv; do
  awk -F'\t' -v f="$f" 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
    $1 == "dT5e-3" || $1 == "dT1e-2" { b = int($(c["h_d"]) / 50); if (b > 4) b = 4; k = $1 SUBSEP b; run[k] = $1; n[k]++
      a1 = $(c["alpha1"]); a2 = $(c["alpha2"]); s1[k] += a1; q1[k] += a1 * a1; s2[k] += a2; q2[k] += a2 * a2 }
    END { for (k in n) { split(k, kk, SUBSEP); m1 = s1[k] / n[k]; m2 = s2[k] / n[k]
            printf "%s\t%s\t%d-%s\t%d\t%.2f\t%.2f\t%.2f\t%.2f\n", f, kk[1], 50 * kk[2], (kk[2] == 4 ? "top" : 50 * kk[2] + 50), n[k],
                   m1, sqrt(q1[k] / n[k] - m1 * m1), m2, sqrt(q2[k] / n[k] - m2 * m2) } }' "$R/$f" | sort -t "$(printf '\t')" -k1,1 -k2,2 -k3,3n
done

echo "# claim 13: file, run, slices, slope of log10 D vs log10 |sigma_yy| above h_c^(sigma)"
hcs() { awk -F'\t' -v r="$1" 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next } $1 == r { print $(c["hc_sigma_d"]) }' "$2"; }
for fr in msd_fits.tsv:dT5.6e-4 msd_fits.tsv:dT1e-3 msd_fits.tsv:dT2.5e-3 msd_fits.tsv:dT5e-3 \
          steady-dT5e-3/msd_fits.tsv:dT5e-3 dT1e-2/msd_fits.tsv:dT1e-2 dT1e-2/steady/msd_fits.tsv:dT1e-2; do
  f=${fr%%:*}; r=${fr#*:}
  case $r in dT1e-2) ps="$R/dT1e-2/profile_summary.tsv";; *) ps="$R/profile_summary.tsv";; esac
  awk -F'\t' -v f="$f" -v r="$r" -v h0="$(hcs "$r" "$ps")" 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
    $1 == r && $(c["D_resolved"]) == 1 && $(c["h_d"]) >= h0 && $(c["D_d2_per_frame"]) > 0 && $(c["sigma_yy"]) != 0 {
      s = $(c["sigma_yy"]); if (s < 0) s = -s; x = log(s) / log(10); y = log($(c["D_d2_per_frame"])) / log(10)
      n++; sx += x; sy += y; sxx += x * x; sxy += x * y }
    END { printf "%s\t%s\t%d\t%.2f\n", f, r, n, (n * sxy - sx * sy) / (n * sxx - sx * sx) }' "$R/$f"
done
