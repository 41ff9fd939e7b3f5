#!/bin/sh
# widths.sh — targeted runs of docs/paper-scale.md ("Departures"): does the unscreened top of
# the column, H − h_c, grow as the width L (the paper's Fig. 2d: H − h_c = 2.5 L for L = 25–60)?
# The stress state is made by the deposition (cycling changes σ_yy by 0.1 %: the wall-friction
# runs of run.sh), so a short run per width measures it: for L = 25, 30, 40, 60 (N = 250 L,
# the same column height; batch 8 L) the default family is deposited with the campaign's
# deposit.cfg, then branched for 30 cycles at 3 ΔT_c (ΔT = 5.6e-4) with branch.cfg; the
# profile tool gives H − h_c^(σ) (breakpoint) and the Janssen length λ per width, and the
# table ends with least-squares lines through the origin of both against L.
# About 14 min of CPU in all, two runs at a time, one thread each.
#   study/paper-scale/targeted/widths.sh BUILD_DIR [OUT_DIR]
# WIDTHS (default "25 30 40 60") lists the widths; an entry L:N sets the grain count too (a
# taller column: "40:15000 60:33000" gives H ~ 9 L, where a column of N = 250 L is only 4-6 L
# tall at L = 40-60), named L40n15000; L:N:SEED another packing (L30n7500s2). CYCLES (default 30) and SKIP (default 10) set the runs.
set -e
b=${1:?usage: widths.sh BUILD_DIR [OUT_DIR]}
here=$(cd "$(dirname "$0")" && pwd); cfg=$here/..
out=${2:-out/targeted-widths}; mkdir -p "$out/runs"; out=$(cd "$out" && pwd)
[ -x "$b/dilato" ] && [ -x "$b/dilato-profile" ] || { echo "widths: $b has no dilato / dilato-profile" >&2; exit 1; }
WIDTHS=${WIDTHS:-"25 30 40 60"}; CYCLES=${CYCLES:-30}; SKIP=${SKIP:-10}
# an entry: L, L:N or L:N:SEED (the packing's seed, default 1)
name() { case $1 in *:*:*) r=${1#*:}; echo "L${1%%:*}n${r%%:*}s${r#*:}";; *:*) echo "L${1%%:*}n${1#*:}";; *) echo "L$1";; esac; }
scene() { # ENTRY KIND -> the scene file of that width (deposit or cycle)
  L=${1%%:*}; N=$((250 * L)); S=1; B=$((8 * L)); n=$(name "$1")
  case $1 in *:*:*) r=${1#*:}; N=${r%%:*}; S=${r#*:};; *:*) N=${1#*:};; esac
  if [ "$2" = deposit ]; then
    sed -e "s/count = 7500;/count = $N;/" -e "s/width = 30.0;/width = $L.0;/" -e "s/batch = 240;/batch = $B;/" \
        -e "s/seed = 1;/seed = $S;/" "$cfg/deposit.cfg" > "$out/deposit-$n.cfg"
  else
    sed -e "s|from = \"[^\"]*\"|from = \"$out/runs/deposit-$n\"|" -e "s/width = 30.0;/width = $L.0;/" \
        -e "s/cycles = 1000;/cycles = $CYCLES;/" "$cfg/branch.cfg" > "$out/cycle-$n.cfg"
  fi
  grep -q "width = $L.0;" "$out/$2-$n.cfg" || { echo "widths: could not set the width in $2-$n.cfg" >&2; exit 1; }
}
pair() { # KIND L... : two at a time
  kind=$1; shift
  while [ $# -gt 0 ]; do
    for e in $1 ${2:-}; do
      scene "$e" "$kind"
      "$b/dilato" run "$out/$kind-$(name "$e").cfg" --out "$out/runs/$kind-$(name "$e")" --threads 1 --quiet &
    done
    wait
    shift
    if [ $# -gt 0 ]; then shift; fi
  done
}
pair deposit $WIDTHS
pair cycle $WIDTHS
files=""; for e in $WIDTHS; do n=$(name "$e"); ln -sf "runs/cycle-$n/series.h5" "$out/$n.h5"; files="$files $out/$n.h5"; done
"$b/dilato-profile" --out "$out" --skip "$SKIP" $files 2> "$out/profile.log"
# H - h_c^(sigma) and lambda vs L: slope of a line through the origin, and the free line
awk -F'\t' 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
  { L = $c["width_d"]; y = $c["H_minus_hc_sigma_d"]; l = $c["janssen_lambda_d"]
    printf "L = %g: H = %.1f d, H - h_c^(sigma) = %.1f d = %.2f L [h_c in %.1f-%.1f], lambda = %.1f d = %.2f L [%.1f, %.1f]\n",
           L, $c["H_d"], y, y / L, $c["hc_sigma_lo_d"], $c["hc_sigma_hi_d"], l, l / L, $c["janssen_lambda_lo_d"], $c["janssen_lambda_hi_d"]
    n++; sx += L; sy += y; sl += l; sxx += L * L; sxy += L * y; sxl += L * l }
  END { if (n < 2) exit
        printf "through the origin: H - h_c^(sigma) = %.2f L, lambda = %.2f L (paper: H - h_c = 2.5 L)\n", sxy / sxx, sxl / sxx
        d = n * sxx - sx * sx
        printf "free line: H - h_c^(sigma) = %.2f L %+.1f d, lambda = %.2f L %+.1f d\n",
               (n * sxy - sx * sy) / d, (sy * sxx - sx * sxy) / d, (n * sxl - sx * sl) / d, (sl * sxx - sx * sxl) / d }' \
  "$out/profile_summary.tsv" | tee "$out/widths.txt"
