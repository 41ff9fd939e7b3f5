#!/bin/sh
# quick_example.sh BUILD_DIR SOURCE_DIR WORK — the README's first command's last step,
# examples/quick/run.sh, end to end: first with no gnuplot on PATH (it exited 2 there in
# 0.2.0, right after saying the tables were written): exit 0, the tables, a message that
# names gnuplot and no PNG; then again with gnuplot where it is installed (the run is
# complete, so only the tools run): the PNGs. The column's last frame (column.png) is drawn
# in both passes, its movie (column.mp4) only where ffmpeg is installed (not on the first
# pass's PATH). Prints the wall time of the first pass.
# tests/plots.sh checks what the gnuplot scripts of the first pass draw.
. "$(dirname "$0")/lib.sh"
b=$1 src=$2 work=$3
dl_workdir "$work"
mkdir bin || fail "cannot make $work/bin"
# a PATH with what run.sh and the tools call, and no gnuplot
for t in sh dirname mkdir ls cat rm mv cp sed grep date uname hostname id; do
  p=$(command -v $t) && ln -s "$p" "$work/bin/$t"
done
t0=$(date +%s)
PATH=$work/bin sh "$src/examples/quick/run.sh" "$b" "$work/out" > "$work/log1" 2>&1; rc=$?
t1=$(date +%s)
[ $rc -eq 0 ] || fail "run.sh without gnuplot: exit $rc: $(tail -3 "$work/log1")"
grep -q "no PNG plots: gnuplot is not on PATH" "$work/log1" || fail "no gnuplot message: $(tail -3 "$work/log1")"
# the column's last frame is drawn without ffmpeg (not on this PATH), and the movie skipped
[ -s "$work/out/column.png" ] || fail "no column.png"
grep -q "no movie: ffmpeg is not on PATH" "$work/log1" || fail "no ffmpeg message: $(tail -3 "$work/log1")"
[ ! -e "$work/out/column.mp4" ] || fail "a movie without ffmpeg?"
ls "$work/out/analysis/"*.tsv > /dev/null 2>&1 || fail "no tables in $work/out/analysis"
! ls "$work/out/analysis/"*.png > /dev/null 2>&1 || fail "PNGs without gnuplot?"
echo "quick_example.sh: without gnuplot: exit 0, $(ls "$work/out/analysis/"*.tsv | wc -l) tables, $((t1 - t0)) s"
sh "$src/tests/plots.sh" "$work/out/analysis" "$src" || fail "the plots' scripts (tests/plots.sh)"
if command -v gnuplot > /dev/null 2>&1; then
  sh "$src/examples/quick/run.sh" "$b" "$work/out" > "$work/log2" 2>&1 || fail "run.sh with gnuplot: $(tail -3 "$work/log2")"
  ls "$work/out/analysis/"*.png > /dev/null 2>&1 || fail "no PNGs with gnuplot"
  echo "quick_example.sh: with gnuplot: $(ls "$work/out/analysis/"*.png | wc -l) PNGs"
  if command -v ffmpeg > /dev/null 2>&1; then
    [ -s "$work/out/column.mp4" ] || fail "ffmpeg is installed but no column.mp4: $(tail -3 "$work/log2")"
    echo "quick_example.sh: with ffmpeg: column.mp4"
  fi
else
  echo "quick_example.sh: gnuplot not installed: the PNG pass skipped"
fi
echo "quick_example.sh: ok"
