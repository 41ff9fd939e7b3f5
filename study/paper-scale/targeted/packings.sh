#!/bin/sh
# packings.sh — the packing statistics of targeted/equal-dT.sh runs (docs/paper-scale.md,
# claim 4): one run of a family at one ΔT is one packing, and at 3 ΔT_c the packings of one
# family scatter by half a decade, so a comparison of two families at equal ΔT/ΔT_c or at
# equal bare ΔT needs several packings of each. Each SET is the OUT_DIR of one equal-dT.sh
# call: one family at one ΔT over several seeds (its summary.tsv, every row one packing).
# Per set: the packings' Δφ after the last cycle, their median (defined with a Δφ ≤ 0 too),
# the mean m and the standard deviation s of log10 Δφ, and the standard error s/√n of m.
# PAIRS="A:B ..." (set names, the folders' base names) adds the distance m_A − m_B in
# decades with its standard error
# √(se_A² + se_B²). A set with a Δφ ≤ 0 (no compaction at all, as at ΔT = 0) gets no log
# statistics ("nan"); a failed run's row is left out and counted.
#   study/paper-scale/targeted/packings.sh SET_DIR...
set -eu
[ $# -ge 1 ] || { echo "usage: packings.sh SET_DIR... (PAIRS=\"A:B ...\" adds distances)" >&2; exit 2; }
for d in "$@"; do
  [ -s "$d/summary.tsv" ] || { echo "packings.sh: $d/summary.tsv: no such file, or empty" >&2; exit 1; }
done
tab=$(mktemp "${TMPDIR:-/tmp}/packings.XXXXXX")
trap 'rm -f "$tab"' EXIT
for d in "$@"; do
  awk -F'\t' -v set="$(basename "$d")" -v file="$d/summary.tsv" '
    NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i
              if (!("dphi_end" in col) || !("cycles" in col) || !("dT" in col)) {
                print "packings.sh: " file ": not an equal-dT.sh summary (no dphi_end, cycles or dT column)" > "/dev/stderr"; exit 1 }
              next }
    $col["dphi_end"] !~ /^-?[0-9.]+(e[-+]?[0-9]+)?$/ { failed++; next }
    { n++; v[n] = $col["dphi_end"] + 0; vals = vals (n > 1 ? "," : "") $col["dphi_end"]
      dt = $col["dT"]; ratio = $col["dT_over_dTc"]; cyc[$col["cycles"]] = 1
      law = $col["kn"] "/" $col["kt"] "/" $col["mu"] }
    END {
      if (n == 0) { print "packings.sh: " file ": no finished run" > "/dev/stderr"; exit 1 }
      nc = 0; for (c in cyc) { nc++; cycles = c }
      if (nc > 1) { print "packings.sh: " file ": runs of different lengths" > "/dev/stderr"; exit 1 }
      pos = 1; for (i = 1; i <= n; i++) { if (v[i] <= 0) pos = 0; w[i] = v[i] }
      for (i = 2; i <= n; i++) for (j = i; j > 1 && w[j - 1] > w[j]; j--) { x = w[j]; w[j] = w[j - 1]; w[j - 1] = x }
      med = sprintf("%.4g", n % 2 ? w[(n + 1) / 2] : (w[n / 2] + w[n / 2 + 1]) / 2)
      ms = sd = se = "nan"
      if (pos) {
        for (i = 1; i <= n; i++) { l[i] = log(v[i]) / log(10); m += l[i] / n }
        ms = sprintf("%.3f", m)
        if (n > 1) {
          for (i = 1; i <= n; i++) ss += (l[i] - m) ^ 2
          s = sqrt(ss / (n - 1)); sd = sprintf("%.3f", s); se = sprintf("%.3f", s / sqrt(n))
        }
      }
      printf "%s\t%s\t%s\t%s\t%s\t%d\t%d\t%s\t%s\t%s\t%s\t%s\n", set, law, dt, ratio, cycles, n, failed, vals, med, ms, sd, se
    }' "$d/summary.tsv"
done > "$tab"
printf 'set\tkn/kt/mu\tdT\tdT_over_dTc\tcycles\tpackings\tfailed\tdphi\tmedian\tmean_log10\tsd_log10\tse_log10\n'
cat "$tab"
[ -n "${PAIRS:-}" ] || exit 0
printf '\npair\tdecades\tse\n'
for p in $PAIRS; do
  a=${p%%:*}; b=${p#*:}
  awk -F'\t' -v a="$a" -v b="$b" '
    $1 == a { ma = $10; sa = $12; fa = 1 } $1 == b { mb = $10; sb = $12; fb = 1 }
    END { if (!fa || !fb) { print "packings.sh: PAIRS: " (fa ? b : a) ": no such set" > "/dev/stderr"; exit 1 }
          if (ma == "nan" || mb == "nan") { printf "%s-%s\tnan\tnan\n", a, b; exit }
          printf "%s-%s\t%+.2f\t%s\n", a, b, ma - mb, (sa == "nan" || sb == "nan") ? "nan" : sprintf("%.2f", sqrt(sa ^ 2 + sb ^ 2)) }' \
    "$tab"
done
