#!/bin/sh
# loose.sh — targeted runs of docs/paper-scale.md ("Departures"): does the arrest of the
# compaction at 3 ΔT_c (`default` p004: flat after 60 cycles) come from our preparation?
# The paper's rain-in gave φ0 = 0.79–0.83 and it "checked that the results do not depend on
# φ0 within this range"; ours gives 0.8167. This deposits the default family (the campaign's
# deposit.cfg, same law, seed 1) with preparations that should pack looser, then branches
# each at ΔT = 5.6e-4 (3 ΔT_c) for CYCLES cycles with the campaign's branch.cfg:
#   nodrag    no settling drag: grains fall freely onto the pile (the drag effect off)
#   batch     10 times the batch (2400 grains, 80 rows) rained at once: a faster flux
#   mu        the deposition at μ = μ_w = 1 (the branch cycles at the family's μ = 0.3;
#             springs above the new Coulomb cap are capped at the branch's first step)
# VARIANTS picks some (default: nodrag mu, which bracket the paper's range: φ0 = 0.829 and
# 0.791 against 0.8167 for deposit.cfg; batch packs as deposit.cfg does, 0.8156). About 1-3 min of one core per deposition and
# 9 min per 200 cycles. Then dilato-compaction on the branches (φ0 is the first frame's φ).
#   study/paper-scale/targeted/loose.sh BUILD_DIR [OUT_DIR]
# BUILD_DIR holds dilato (the campaign's DIR/build, so the physics is the campaign's); TOOLS
# (default BUILD_DIR) the analysis tools.
set -eu
b=${1:?usage: loose.sh BUILD_DIR [OUT_DIR]}; here=$(cd "$(dirname "$0")" && pwd)
out=${2:-out/targeted-loose}; mkdir -p "$out/runs"; out=$(cd "$out" && pwd)
cycles=${CYCLES:-200}
variants=${VARIANTS:-nodrag mu}
camp="$here/.."
tools=${TOOLS:-$b}
[ -x "$b/dilato" ] && [ -x "$tools/dilato-compaction" ] || { echo "loose.sh: need $b/dilato and $tools/dilato-compaction (TOOLS=)" >&2; exit 1; }

done_run() { grep -qx 'stage = done' "$1/status.txt" 2>/dev/null; }   # finished: rerunning skips it
deposit_cfg() { # VARIANT -> scene text on stdout
  case "$1" in
    nodrag) sed 's/, "drag", "dilation"\]/, "dilation"]/' "$camp/deposit.cfg" ;;
    batch)  sed 's/batch = 240;/batch = 2400;/' "$camp/deposit.cfg" ;;
    mu)     sed 's/mu = 0.3;/mu = 1.0;/' "$camp/deposit.cfg" ;;
    *) echo "loose.sh: unknown variant $1 (nodrag, batch, mu)" >&2; exit 2 ;;
  esac
}
for v in $variants; do
  deposit_cfg "$v" > "$out/deposit-$v.cfg"
  cmp -s "$out/deposit-$v.cfg" "$camp/deposit.cfg" && { echo "loose.sh: variant $v changed nothing in deposit.cfg" >&2; exit 2; }
  sed -e "s|\"../runs/deposit/points/p000\"|\"$out/runs/deposit-$v\"|" \
      -e "s/cycles = 1000;/cycles = $cycles;/" "$camp/branch.cfg" > "$out/cycle-$v.cfg"
  grep -q "$out/runs/deposit-$v" "$out/cycle-$v.cfg" || { echo "loose.sh: branch.cfg has no grains.from to replace" >&2; exit 2; }
done
for v in $variants; do
  done_run "$out/runs/deposit-$v" && continue
  "$b/dilato" run "$out/deposit-$v.cfg" --out "$out/runs/deposit-$v" --threads 1 --quiet &
done; wait
for v in $variants; do
  done_run "$out/runs/cycle-$v" && continue
  "$b/dilato" run "$out/cycle-$v.cfg" --out "$out/runs/cycle-$v" --threads 1 --quiet &
done; wait
files=""
for v in $variants; do ln -sf "runs/cycle-$v/series.h5" "$out/$v.h5"; files="$files $out/$v.h5"; done
"$tools/dilato-compaction" --out "$out" $files
