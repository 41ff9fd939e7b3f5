#!/bin/sh
# equal-dT.sh — targeted runs of docs/paper-scale.md (claim 4, Fig. 1c): do the material
# families compact alike at equal ΔT/ΔT_c, as the paper says, or at equal ΔT? Each family
# of the campaign is deposited with its own law exactly as deposit.sweep does (the
# campaign's deposition is reused when it has finished), then cycled from that packing with
# its own law at one bare amplitude ΔT (default 2.291e-3 = 3 ΔT_c of the k_t 3300 family)
# for CYCLES cycles (default 20: the first look; Δφ(20) of the two campaign runs at this
# ΔT, k_t 3300 and the default law at 2.5e-3, was 9.7e-4 and 7.7e-4, and Δφ(1000) of the
# two differs by 11 %). Per family: ΔT_c, ΔT/ΔT_c, Δφ after 5, 10 and CYCLES cycles, and
# the mean kinetic energy at phase 0 over the second half of the cycles (how agitated the
# column stays between cycles). S (default 25000, the campaign's) sets the steps per cycle:
# `S=75000 CYCLES=5` is the accuracy check of the families (the accuracy study of the
# campaign was made on the default family); rows are added to OUT/summary.tsv, runs named
# NAME_S75000. FAMILIES="name:deposit-point:kn:kt:mu[:seed] ..." picks the families
# (deposit-point "-": deposited here from deposit.cfg with that law and grains.seed (default
# 1), for a family or a packing outside the campaign). WIDTH (default 30, the paper's L)
# deposits and cycles a column of that width at the paper's height: N = 250 WIDTH grains,
# rained in batches of 8 WIDTH (the narrow/ variant is WIDTH=15: pass its campaign folder,
# whose deposit points are at L = 15); runs named NAME_L<WIDTH>.
#   study/paper-scale/targeted/equal-dT.sh CAMPAIGN_DIR BUILD_DIR [OUT_DIR]
# About 1 min of one core per family and cycle count 20, plus 2 min per deposition that the
# campaign has not done yet. Writes OUT/summary.tsv, OUT/NAME/ (the runs) and OUT/NAME.tsv
# (φ and KE per cycle).
set -eu
camp=${1:?usage: equal-dT.sh CAMPAIGN_DIR BUILD_DIR [OUT_DIR]}
b=${2:?usage: equal-dT.sh CAMPAIGN_DIR BUILD_DIR [OUT_DIR]}
out=${3:-out/equal-dT}
here=$(cd "$(dirname "$0")" && pwd)
DT=${DT:-2.291e-3}
CYCLES=${CYCLES:-20}
S=${S:-25000}   # steps per cycle (the campaign's); S=75000 is the paper's
WIDTH=${WIDTH:-30}
sfx=""; [ "$S" = 25000 ] || sfx="_S$S"
[ "$WIDTH" = 30 ] || sfx="${sfx}_L$WIDTH"
case $WIDTH in ''|*[!0-9]*|0) echo "equal-dT.sh: WIDTH=$WIDTH: a whole number of diameters, at least 1" >&2; exit 2;; esac
count=$((250 * WIDTH)); batch=$((8 * WIDTH))
[ -x "$b/dilato" ] || { echo "equal-dT.sh: $b/dilato not found" >&2; exit 1; }
# the series are read by the analysis tools (TOOLS, default BUILD_DIR): dilato-compaction
# (φ per cycle, 17 digits) and dilato-observables (the kinetic energy per frame)
tools=${TOOLS:-$b}
[ -x "$tools/dilato-compaction" ] && [ -x "$tools/dilato-observables" ] ||
  { echo "equal-dT.sh: no dilato-compaction and dilato-observables in $tools (set TOOLS)" >&2; exit 1; }
mkdir -p "$out"; out=$(cd "$out" && pwd)
# name deposit-point kn kt mu: the campaign's families (deposit.sweep's point order)
FAMILIES=${FAMILIES:-"default:p000:1e5:3.3e4:0.3 kt3300:p003:1e5:3300:0.5 kt100:p004:1e5:100:0.5 kn1e4:p005:1e4:3.3e4:0.5"}
# holds FILE TEXT...: FILE (a scene edited by sed) holds every TEXT, so every edit took
holds() {
  _file=$1; shift
  for _text in "$@"; do grep -q "$_text" "$_file" || return 1; done
}
# the deposition of point P: the campaign's when finished, else run here from its scene;
# P = "-": a family outside the campaign, deposited here from deposit.cfg with its own law
deposition() {
  if [ "$1" = - ]; then
    # one deposition per law, shared by every run of that law (a finished one is resumed
    # with nothing left to do)
    law="deposit-kn$kn-kt$kt-mu$mu"; [ "$seed" = 1 ] || law="$law-seed$seed"
    [ "$WIDTH" = 30 ] || law="$law-L$WIDTH"
    sed -e "s/kn = 1e5; eta = 100.0; kt = 3.3e4; mu = 0.3;/kn = $kn; eta = 100.0; kt = $kt; mu = $mu;/" \
        -e "s/seed = 1;/seed = $seed;/" -e "s/count = 7500;/count = $count;/" \
        -e "s/width = 30.0;/width = $WIDTH.0;/" -e "s/batch = 240;/batch = $batch;/" \
        "$here/../deposit.cfg" > "$out/$law.cfg"
    holds "$out/$law.cfg" "kt = $kt; mu = $mu;" "seed = $seed;" "count = $count;" "width = $WIDTH.0;" "batch = $batch;" ||
      { echo "equal-dT.sh: deposit.cfg's contact, grains, container or deposition line changed" >&2; return 1; }
    echo "equal-dT.sh: deposition of $name here (not a campaign family)" >&2
    "$b/dilato" run "$out/$law.cfg" --out "$out/$law" --threads 1 --quiet >&2 || return 1
    echo "$out/$law"; return
  fi
  d="$camp/runs/deposit/points/$1"
  if [ "$(cut -d' ' -f1 "$d/exit" 2>/dev/null)" = 0 ]; then echo "$d"; return; fi
  [ -f "$d/scene.cfg" ] || { echo "equal-dT.sh: $d/scene.cfg missing: start the campaign once (it expands deposit.sweep)" >&2; exit 1; }
  echo "equal-dT.sh: deposition $1 here (the campaign has not finished it)" >&2
  # a finished deposition is resumed with nothing left to do
  "$b/dilato" run "$d/scene.cfg" --out "$out/deposit-$1" --threads 1 --quiet >&2 || return 1
  echo "$out/deposit-$1"
}
[ -s "$out/summary.tsv" ] || echo "family	kn	kt	mu	dTc	dT	dT_over_dTc	source	steps_per_cycle	dphi_5	dphi_10	dphi_end	cycles	ke_phase0_second_half" > "$out/summary.tsv"
for f in $FAMILIES; do
  IFS=: read -r name pt kn kt mu seed <<EOF
$f
EOF
  seed=${seed:-1}
  [ "$seed" = 1 ] || [ "$pt" = - ] || { echo "equal-dT.sh: $name: a seed is for a deposition here (deposit-point -), not for $pt" >&2; exit 2; }
  dtc=$(awk -v a="$kn" -v c="$kt" -v m="$mu" 'BEGIN { printf "%.6g", 2 * 9.81 * sqrt(m / (a * c)) }')
  row="$name$sfx	$kn	$kt	$mu	$dtc	$DT	$(awk -v a="$DT" -v c="$dtc" 'BEGIN { printf "%.3g", a / c }')"
  # a deposition or run that fails (the simulator's overlap limit, say) gives a row with
  # its message, and the others go on
  if ! src=$(deposition "$pt" 2> "$out/$name$sfx.err"); then
    cat "$out/$name$sfx.err" >&2
    printf '%s\tdeposition failed: %s\n' "$row" "$(grep -v '^equal-dT.sh: deposition' "$out/$name$sfx.err" | tail -1)" >> "$out/summary.tsv"
    tail -1 "$out/summary.tsv"; continue
  fi
  name=$name$sfx
  sed -e "s|from = \"[^\"]*\";|from = \"$src\";|" -e "s/amplitude = [^;]*;/amplitude = $DT;/" \
      -e "s/cycles = 1000;/cycles = $CYCLES;/" -e "s/steps_per_cycle = 25000;/steps_per_cycle = $S;/" \
      -e "s/kn = 1e5; eta = 100.0; kt = 3.3e4; mu = 0.3;/kn = $kn; eta = 100.0; kt = $kt; mu = $mu;/" \
      -e "s/width = 30.0;/width = $WIDTH.0;/" "$here/../branch.cfg" > "$out/$name.cfg"
  holds "$out/$name.cfg" "kt = $kt; mu = $mu;" "width = $WIDTH.0;" ||
    { echo "equal-dT.sh: branch.cfg's contact or container line changed" >&2; exit 1; }
  if ! "$b/dilato" run "$out/$name.cfg" --out "$out/$name" --threads 1 --quiet 2> "$out/$name.err"; then
    cat "$out/$name.err" >&2
    printf '%s\trun failed: %s\n' "$row" "$(tail -1 "$out/$name.err")" >> "$out/summary.tsv"
    tail -1 "$out/summary.tsv"; continue
  fi
  "$tools/dilato-compaction" --no-plot --out "$out/$name" "$out/$name/series.h5" > /dev/null 2>&1 &&
    "$tools/dilato-observables" --out "$out/$name" "$out/$name/series.h5" > /dev/null 2>&1 ||
    { echo "equal-dT.sh: the analysis of $out/$name/series.h5 failed" >&2; exit 1; }
  # the table φ and KE per cycle, then the row: Δφ at 5, 10 and the last cycle n, n, and
  # the mean KE of the second half of the cycles
  awk -F'\t' 'NR == FNR { if (FNR > 1) phi[$2] = $3; next }
               FNR == 1 { for (k = 1; k <= NF; k++) if ($k == "ke") kc = k; next }
               { ke[FNR - 2] = $kc }
               END { print "cycle\tphi\tke" > T
                     n = -1; for (c in phi) if (c + 0 > n) n = c + 0
                     for (c = 0; c <= n; c++) printf "%d\t%s\t%.6g\n", c, phi[c], ke[c] > T
                     at5 = n >= 5 ? sprintf("%.4g", phi[5] - phi[0]) : "nan"
                     at10 = n >= 10 ? sprintf("%.4g", phi[10] - phi[0]) : "nan"
                     s = 0; m = 0; for (c = int(n / 2) + 1; c <= n; c++) { s += ke[c]; m++ }
                     printf "%s\t%s\t%.4g\t%d\t%.4g\n", at5, at10, phi[n] - phi[0], n, s / m }' \
      T="$out/$name.tsv" "$out/$name/compaction_$name.tsv" "$out/$name/observables_$name.tsv" > "$out/$name.row"
  printf '%s\t%s\t%s\t%s\n' "$row" "$src" "$S" "$(cat "$out/$name.row")" >> "$out/summary.tsv"
  rm -f "$out/$name.row" "$out/$name.err"
  tail -1 "$out/summary.tsv"
done
