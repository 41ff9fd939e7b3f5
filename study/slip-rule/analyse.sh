#!/bin/sh
# analyse.sh RUNS [BIN] — the tables of every finished point of the slip-rule study, then
# the statistics over packings (stats.py). RUNS is the folder holding the sweep folders
# accuracy/, decisive/, decisive13/, readings/, rcut/ (readings-cut.sweep), rkt/ (readings-kt.sweep) and families/
# (README.md); BIN the folder of the dilato binaries (default: build/ of this checkout). Each point is analysed with the product's tools only:
#   dilato-compaction  phi per cycle;
#   dilato-observables phase-0 phi and KE, medians over the window of README.md (150-200);
#   dilato-msd         horizontal MSD per slice in the window (frames 150 on, lag 1 cycle);
#   dilato-energy      the energy budget per cycle of the windows of energy.sweep.
# Tables land in study/slip-rule/results/<sweep>/<point>/, the statistics in
# study/slip-rule/results/ (stats.py). A point whose run is not done is skipped.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
runs=$1
bin=${2:-$here/../../build}
out=$here/results
# SWEEPS (environment) picks some of them, e.g. SWEEPS=rcut for a point just finished
for sweep in ${SWEEPS:-accuracy decisive decisive13 readings rcut rkt families}; do
  [ -d "$runs/$sweep/points" ] || continue
  for p in "$runs/$sweep"/points/p*; do
    name=$(basename "$p")
    [ -f "$p/exit" ] && [ "$(cut -d' ' -f1 "$p/exit")" = 0 ] || continue
    d=$out/$sweep/$name
    mkdir -p "$d"
    # the point's own scene (rule, amplitude, setting, packing) beside its tables
    grep -v '^#' "$p/scene.cfg" > "$d/scene.cfg"
    grep '^# dilato' "$p/scene.cfg" >> "$d/scene.cfg" || true
    "$bin/dilato-compaction" --no-plot --out "$d" "$p/series.h5" > /dev/null 2>&1
    last=$(awk -F'\t' 'END { print $2 }' "$d/compaction_$name.tsv")
    # the window: the last quarter of the run (150-200 for the 200-cycle runs, 300-400 for the
    # decisive set continued to 400: README.md, "Beyond 200 cycles")
    from=$((last * 3 / 4)); to=$last
    [ "$last" -eq 200 ] && [ "$sweep" != rcut ] && [ "$sweep" != rkt ] && [ "$sweep" != families ] && { from=150; to=200; }
    "$bin/dilato-observables" --out "$d" --from $from --to $to "$p/series.h5" > /dev/null 2>&1
    "$bin/dilato-msd" --no-plot --skip $from --short 1:2 --long 1:2 --out "$d" "$p/series.h5" > /dev/null 2>&1 || true
    # the readings: the hot spots of the window too (the Delta T = 0 control is their floor)
    { [ "$sweep" = rcut ] || [ "$sweep" = rkt ]; } && "$bin/dilato-hotspots" --no-plot --skip $from --out "$d" "$p/series.h5" > /dev/null 2>&1 || true
    rm -f "$d"/*.gp "$d"/dilato.gp
    echo "analyse.sh: $sweep/$name: $last cycles, window $from-$to"
  done
done
# the energy windows (energy.sweep): the budget per cycle
if [ -d "$runs/energy/points" ]; then
  for p in "$runs/energy"/points/p*; do
    name=$(basename "$p")
    [ -f "$p/exit" ] && [ "$(cut -d' ' -f1 "$p/exit")" = 0 ] || continue
    d=$out/energy/$name
    mkdir -p "$d"
    grep -v '^#' "$p/scene.cfg" > "$d/scene.cfg"
    grep '^# dilato' "$p/scene.cfg" >> "$d/scene.cfg" || true
    "$bin/dilato-energy" --out "$d" "$p/series.h5" > /dev/null 2>&1
    "$bin/dilato-observables" --out "$d" "$p/series.h5" > /dev/null 2>&1
    echo "analyse.sh: energy/$name"
  done
fi
/usr/bin/python3 "$here/stats.py" "$out"
