#!/bin/sh
# run_effects.sh — what each effect costs: bench/effects on the settled paper packing.
#
#   bench/run_effects.sh [BUILD_DIR] [--steps K] [--reps R] [--threads T]
#
# Makes (once) the cached paper packing bench/cache/paper.csv through run_peer.py
# --packing-only, then runs BUILD_DIR/bench/effects (default build-bench) on it with the
# paper scene; the table goes to stdout and to bench/results/effects.txt (with the
# machine, the load and the commit). Defaults: 20000 timed steps, 3 repetitions, 1 thread.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
build="$root/build-bench"
case "${1:-}" in -*|"") ;; *) build=$1; shift ;; esac
exe="$build/bench/effects"
[ -x "$exe" ] || { echo "run_effects.sh: $exe missing: cmake --build $build --target bench_effects" >&2; exit 2; }
csv=$(python3 "$here/run_peer.py" --build "$build" --packing-only)
mkdir -p "$here/results"
out="$here/results/effects.txt"
{
  echo "# run_effects.sh, $(date -Iseconds), $(hostname), $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) CPUs"
  echo "# repository HEAD $(git -C "$root" rev-parse --short=12 HEAD 2>/dev/null || echo unknown); uptime:$(uptime | sed 's/.*load/ load/')"
  "$exe" "$csv" "$root/examples/paper/paper.cfg" --steps 20000 --reps 3 "$@"
  echo "# uptime at end:$(uptime | sed 's/.*load/ load/')"
} | tee "$out"
