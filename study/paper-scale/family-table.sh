#!/bin/sh
# family-table.sh — claim 4 (Fig. 1c) run by run, as one Markdown table: each material
# family's runs with Δφ after the compared number of cycles, and beside it the default
# family's Δφ at the same ΔT/ΔT_c (what the paper's collapse predicts) and at the same bare
# ΔT (the comparison ΔT_c has to beat), both interpolated by dilato-compaction.
#   study/paper-scale/family-table.sh ANALYSIS_DIR > table.md
# ANALYSIS_DIR holds dilato-compaction's compaction_summary.tsv and compaction_spread.tsv
# (study/paper-scale/results/paper-scale/). The reference family is family 0 of the
# summary (the default family when it is in the analysis); REF=N picks another.
# A Δφ that is not above twice its noise (dphi_err) is marked "≤ 2σ"; "—" where the
# reference family has no run on both sides of the point, or has Δφ ≤ 0 there.
set -u
d=${1:?usage: family-table.sh ANALYSIS_DIR}
sum="$d/compaction_summary.tsv"; spr="$d/compaction_spread.tsv"
for f in "$sum" "$spr"; do [ -r "$f" ] || { echo "family-table: cannot read $f" >&2; exit 1; }; done
awk -F'\t' -v ref="${REF:-0}" -v sum="$sum" -v spr="$spr" '
  # the columns by name, so that a column added later does not shift them
  function col(h, name,   i) { for (i = 1; i <= NF; i++) if ($i == name) return i
                               printf "family-table: %s: no column %s\n", h, name > "/dev/stderr"; bad = 1; exit 1 }
  # 1e5, 3.3e4, 3300, 0.3; 1.7e-4 (two digits); nan → —
  function e(v,   m, t) { t = sprintf("%.4e", v); split(t, m, "e"); sub(/0+$/, "", m[1]); sub(/\.$/, "", m[1])
                          return (m[2] + 0 >= -1 && m[2] + 0 <= 3) ? sprintf("%g", v) : m[1] "e" (m[2] + 0) }
  function s2(v,   m) { split(sprintf("%.1e", v), m, "e"); return m[1] "e" (m[2] + 0) }
  function g(x) { return (x == "nan" || x == "") ? "—" : s2(x) }
  function dec(x) { return (x == "nan" || x == "") ? "" : sprintf(" (%+.2f dec)", x) }
  FILENAME == spr && FNR == 1 { sr = col(spr, "run"); so = col(spr, "other_family")
                                sx = col(spr, "other_dphi_at_x"); slx = col(spr, "log10_ratio")
                                st = col(spr, "other_dphi_at_dT"); slt = col(spr, "log10_ratio_at_dT"); next }
  FILENAME == spr { if ($so == ref) { atx[$sr] = g($sx) dec($slx); att[$sr] = g($st) dec($slt) }; next }
  FNR == 1 { r = col(sum, "run"); a = col(sum, "amplitude"); kn = col(sum, "kn"); kt = col(sum, "kt")
             mu = col(sum, "mu"); x = col(sum, "dT_over_dTc"); p0 = col(sum, "phi0"); nc = col(sum, "n_cycles")
             dp = col(sum, "dphi"); de = col(sum, "dphi_err"); fa = col(sum, "family"); next }
  { n++; fam[n] = $fa; run[n] = $r; amp[n] = $a; xx[n] = $x; phi0[n] = $p0; cyc[n] = $nc
    dphi[n] = $dp; err[n] = $de; law[$fa] = e($kn) ", " e($kt) ", " $mu }
  END {
    if (bad) exit 1
    if (!(ref in law)) { printf "family-table: %s: no family %s\n", sum, ref > "/dev/stderr"; exit 1 }
    # rows by family, then amplitude: an insertion sort of the row numbers (a few dozen rows)
    for (i = 1; i <= n; i++) o[i] = i
    for (i = 2; i <= n; i++)
      for (j = i; j > 1 && (fam[o[j-1]] > fam[o[j]] || (fam[o[j-1]] == fam[o[j]] && amp[o[j-1]] + 0 > amp[o[j]] + 0)); j--) {
        k = o[j]; o[j] = o[j-1]; o[j-1] = k
      }
    printf "| family (k_n, k_t, μ) | run | ΔT | ΔT/ΔT_c | φ0 | cycles | Δφ ± noise | (%s) at equal ΔT/ΔT_c | (%s) at equal ΔT |\n", law[ref], law[ref]
    print "|---|---|---|---|---|---|---|---|---|"
    for (q = 1; q <= n; q++) {
      i = o[q]
      small = (dphi[i] + 0 <= 2 * err[i]) ? " (≤ 2σ)" : ""
      other = (fam[i] == ref) ? "| | " : sprintf("| %s | %s ", (run[i] in atx) ? atx[run[i]] : "—", (run[i] in att) ? att[run[i]] : "—")
      printf "| %s | %s | %s | %.3g | %.4f | %d | %s ± %s%s %s|\n", law[fam[i]], run[i], e(amp[i]), xx[i],
             phi0[i], cyc[i], s2(dphi[i]), s2(err[i]), small, other
    }
  }' "$spr" "$sum"
