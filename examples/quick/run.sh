#!/bin/sh
# run.sh — the default example end to end: run the quick scene (rain-in, settling,
# relaxation, 16 thermal cycles; checkpoints and a snapshot series), then every
# analysis tool on the series (tables, and PNG plots where gnuplot is installed), and
# `dilato movie`: the last frame as column.png, and the 16 cycles as column.mp4 where
# ffmpeg is installed.
#   usage: examples/quick/run.sh [BUILD_DIR] [OUT_DIR]     (defaults: build out/quick)
# Rerunning resumes from the newest checkpoint in OUT_DIR/restart (nothing to do when the
# run is complete) and redraws the plots.
set -e
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-build}
out=${2:-out/quick}
bin="$build/dilato"
[ -x "$bin" ] || { echo "run.sh: $bin not found: build first (see README)" >&2; exit 1; }
"$bin" run "$here/quick.cfg" --out "$out"
s="$out/series.h5"
a="$out/analysis"
mkdir -p "$a"
# 16 frames: skip only the first 2 (the paper skips 20 of 1000)
"$build/dilato-compaction" --out "$a" "$s"
"$build/dilato-profile" --out "$a" --skip 2 "$s"
"$build/dilato-msd" --out "$a" --skip 2 --short 1:3 --long 4:8 "$s"
"$build/dilato-pdf" --out "$a" --skip 2 "$s"
"$build/dilato-hotspots" --out "$a" "$s"
"$build/dilato-trajectory" --out "$a" --height 25 "$s"
# the column: the last frame (no ffmpeg needed) and the movie of every frame (ffmpeg)
"$bin" movie "$s" --out "$out/column.png" --log --quiet
if command -v ffmpeg > /dev/null 2>&1; then
  "$bin" movie "$s" --out "$out/column.mp4" --log --width 480 --quiet
  echo "run.sh: the column: $out/column.png (the last frame) and $out/column.mp4 (every frame)"
else
  echo "run.sh: the column: $out/column.png (the last frame); no movie: ffmpeg is not on PATH (Debian: ffmpeg, which sh scripts/install-deps.sh --readers installs)"
fi
if ls "$a"/*.png > /dev/null 2>&1; then
  echo "run.sh: outputs in $out: series.h5 (+ series.xdmf for ParaView), restart/ckpt-*.h5, analysis/*.tsv and *.png"
  ls "$a"/*.png
else
  # the tools write their tables (and gnuplot scripts) without gnuplot: that is a result
  echo "run.sh: outputs in $out: series.h5 (+ series.xdmf for ParaView), restart/ckpt-*.h5, analysis/*.tsv;"
  echo "run.sh: no PNG plots: gnuplot is not on PATH (Debian: gnuplot-nox); run this again after installing it to draw them"
fi
