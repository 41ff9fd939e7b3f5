#!/bin/sh
# rr_throughput.sh — round robin of bench/throughput over several builds, for a bisection:
# each round runs every build once, in the order given, so that the machine's drift (a
# host whose speed moves by 10 % within minutes) falls on all of them alike; a build is
# judged by its per-round ratio to the first build, not by its own median.
#   bench/rr_throughput.sh BUILD_1 BUILD_2 ... > raw.txt
# ROUNDS (default 5), THREADS (default 2: one thread count), STEPS (default 6000), PACKING
# (default bench/cache/paper.csv, from bench/make_packing), SCENE (default
# examples/paper/paper.cfg). Every build runs `throughput PACKING SCENE --steps STEPS --reps 3
# --threads THREADS` (median of 3); they must all end on the same state hash. The last
# lines give, per build, the median over the rounds and the median and range of its
# per-round ratio to BUILD_1. Run it on quiet cores (stop a campaign first).
set -eu
[ $# -ge 2 ] || { echo "usage: rr_throughput.sh BUILD_1 BUILD_2 [BUILD ...]" >&2; exit 2; }
R=${ROUNDS:-5}; th=${THREADS:-2}; st=${STEPS:-6000}
root=$(cd "$(dirname "$0")/.." && pwd)
pk=${PACKING:-$root/bench/cache/paper.csv}; sc=${SCENE:-$root/examples/paper/paper.cfg}
[ -s "$pk" ] || { echo "rr_throughput: $pk missing: build/bench/make_packing $sc $pk 1" >&2; exit 1; }
for b in "$@"; do [ -x "$b/bench/throughput" ] || { echo "rr_throughput: $b/bench/throughput not built" >&2; exit 1; }; done
t=$(mktemp)
trap 'rm -f "$t"' EXIT
echo "# round robin of bench/throughput, $(date -u '+%F %T') UTC, host $(hostname), $(nproc) cores"
echo "# throughput $pk $sc --steps $st --reps 3 --threads $th; $R rounds"
i=0
for b in "$@"; do i=$((i + 1)); echo "# build $i = $b"; done
echo "# round build p-steps/s state_hash"
for r in $(seq 1 "$R"); do
  i=0
  for b in "$@"; do
    i=$((i + 1))
    # the line of the asked thread count (some versions print the 1-thread line as well)
    l=$("$b/bench/throughput" "$pk" "$sc" --steps "$st" --reps 3 --threads "$th" |
        awk -v th="$th" '$1 ~ /^[0-9]+$/ && $2 == th { print $3, $5; exit }')
    [ -n "$l" ] || { echo "rr_throughput: $b gave no $th-thread line" >&2; exit 1; }
    echo "$r $i $l" | tee -a "$t"
  done
done
[ "$(awk '{ print $4 }' "$t" | sort -u | wc -l)" = 1 ] || { echo "rr_throughput: the builds end on different state hashes" >&2; exit 1; }
echo "# per build: median rate over the rounds; median [min-max] of its per-round ratio to build 1"
awk -v n=$# '
  function med(a, m,   p, q, x) { for (p = 1; p <= m; p++) for (q = p + 1; q <= m; q++) if (a[q] < a[p]) { x = a[p]; a[p] = a[q]; a[q] = x }
                                  return (m % 2) ? a[(m + 1) / 2] : (a[m / 2] + a[m / 2 + 1]) / 2 }
  { v[$1, $2] = $3; if ($1 > R) R = $1 }
  END { for (i = 1; i <= n; i++) { m = 0; k = 0
          for (r = 1; r <= R; r++) { a[++m] = v[r, i]; c[++k] = v[r, i] / v[r, 1] }
          x = med(a, m); y = med(c, k)
          printf "build %d: median %.4g, ratio to build 1 %.3f [%.3f-%.3f]\n", i, x, y, c[1], c[k] } }' "$t"
