#!/bin/sh
# run.sh — the targeted runs of docs/paper-scale.md ("Departures"): is H − h_c^(σ) set by the
# wall friction, which the paper does not state? Deposits the default family with μ_w = 0.6
# and 1.0 and cycles each for 30 cycles at 3 ΔT_c (about 20 min of CPU in all), then the
# profile tool. The μ_w = 0.3 reference is the campaign's accuracy-S p000.
#   study/paper-scale/targeted/run.sh BUILD_DIR [OUT_DIR]
set -e
b=${1:?usage: run.sh BUILD_DIR [OUT_DIR]}; here=$(cd "$(dirname "$0")" && pwd)
out=${2:-out/targeted}; mkdir -p "$out/runs"
for mw in 0.6 1.0; do
  "$b/dilato" run "$here/deposit-muw$mw.cfg" --out "$out/runs/deposit-muw$mw" --threads 1 --quiet &
done; wait
for mw in 0.6 1.0; do
  sed "s|\"runs/deposit-muw$mw\"|\"$(cd "$out" && pwd)/runs/deposit-muw$mw\"|" "$here/cycle-muw$mw.cfg" > "$out/cycle-muw$mw.cfg"
  "$b/dilato" run "$out/cycle-muw$mw.cfg" --out "$out/runs/cycle-muw$mw" --threads 1 --quiet &
done; wait
for mw in 0.6 1.0; do ln -sf "runs/cycle-muw$mw/series.h5" "$out/muw$mw.h5"; done
"$b/dilato-profile" --out "$out" --skip 10 "$out/muw0.6.h5" "$out/muw1.0.h5"
