#!/bin/sh
# run_accuracy.sh — "how small must dt be, and how many steps per cycle do I need?"
#
#   bench/run_accuracy.sh [BUILD_DIR] [--quick] [accuracy options]
#
# Runs BUILD_DIR/bench/accuracy (default build-bench) with its column depositions cached
# in bench/cache/, writes the table to bench/results/accuracy.txt, the data to
# bench/results/accuracy-{dt,spc}.tsv and the plot (gnuplot, bench/accuracy.gp) to
# bench/results/accuracy.png. With --quick the outputs are named accuracy-quick*.
# About 20 min on a loaded 2-core machine (--quick: under 1 min).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
build="$root/build-bench"
case "${1:-}" in -*|"") ;; *) build=$1; shift ;; esac
exe="$build/bench/accuracy"
[ -x "$exe" ] || { echo "run_accuracy.sh: $exe missing: cmake --build $build --target bench_accuracy" >&2; exit 2; }
name=accuracy
for a in "$@"; do [ "$a" = --quick ] && name=accuracy-quick; done
mkdir -p "$here/results" "$here/cache"
[ -f "$here/cache/.gitignore" ] || echo '*' > "$here/cache/.gitignore"
res="$here/results/$name"
{
  echo "# run_accuracy.sh, $(date -Iseconds), $(hostname), $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) CPUs"
  echo "# repository HEAD $(git -C "$root" rev-parse --short=12 HEAD 2>/dev/null || echo unknown); uptime:$(uptime | sed 's/.*load/ load/')"
  rc=0
  "$exe" --cache "$here/cache" --data "$res" "$@" || rc=$?
  echo "$rc" > "$res.rc"
  echo "# uptime at end:$(uptime | sed 's/.*load/ load/')"
} | tee "$res.txt"
rc=$(cat "$res.rc"); rm -f "$res.rc"
if command -v gnuplot >/dev/null 2>&1; then
  title=$(sed -n 's/^# accuracy[^:]*: //p' "$res.txt" | sed 's/ at start$//; s/; load average/; loaded machine, load average/')
  gnuplot -e "prefix='$res'; title='$title'" "$here/accuracy.gp" && echo "plot: $res.png"
else
  echo "run_accuracy.sh: gnuplot not found, no plot" >&2
fi
exit "$rc"
