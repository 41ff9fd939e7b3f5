#!/bin/sh
# ab_throughput.sh — alternating A/B of bench/throughput between two builds, on the same
# packing and scene, so that a change is judged against the machine's drift of the moment.
#   bench/ab_throughput.sh BUILD_A BUILD_B [ROUNDS] > raw.txt
# Each round runs A then B (`throughput PACKING SCENE --steps $STEPS --reps 3 --threads 1,2`,
# median of the 3 repetitions per line); the last lines give, per build and thread count,
# the median over the rounds and B/A. Both builds must end on the same state hash (the run
# stops with an error otherwise). Run it on quiet cores (stop a campaign first).
# PACKING (default bench/cache/paper.csv, from bench/make_packing), SCENE (default
# examples/paper/paper.cfg), STEPS (default 6000); LABEL_A, LABEL_B name the builds.
set -eu
A=${1:?usage: ab_throughput.sh BUILD_A BUILD_B [ROUNDS]}; B=${2:?usage: ab_throughput.sh BUILD_A BUILD_B [ROUNDS]}
R=${3:-4}
root=$(cd "$(dirname "$0")/.." && pwd)
pk=${PACKING:-$root/bench/cache/paper.csv}; sc=${SCENE:-$root/examples/paper/paper.cfg}; st=${STEPS:-6000}
[ -s "$pk" ] || { echo "ab_throughput: $pk missing: build/bench/make_packing $sc $pk 1" >&2; exit 1; }
for b in "$A" "$B"; do [ -x "$b/bench/throughput" ] || { echo "ab_throughput: $b/bench/throughput not built" >&2; exit 1; }; done
t=$(mktemp)
echo "# A/B of bench/throughput, $(date -u '+%F %T') UTC, host $(hostname), $(nproc) cores"
echo "# A = $A (${LABEL_A:-$("$A/dilato" --version 2>/dev/null | head -1)}), B = $B (${LABEL_B:-$("$B/dilato" --version 2>/dev/null | head -1)})"
echo "# throughput $pk $sc --steps $st --reps 3 --threads 1,2; rounds A, B alternating"
echo "# N threads p-steps/s z state_hash"
for r in $(seq 1 "$R"); do
  for x in A B; do
    eval d=\$$x
    echo "== $x $r"
    "$d/bench/throughput" "$pk" "$sc" --steps "$st" --reps 3 --threads 1,2 > "$t.run"
    grep -E '^[0-9]+[[:space:]]' "$t.run"
    grep -E '^[0-9]+[[:space:]]' "$t.run" | awk -v x="$x" '{ print x, $2, $3, $5 }' >> "$t"
  done
done
[ "$(awk '{ print $4 }' "$t" | sort -u | wc -l)" = 1 ] || { echo "ab_throughput: the builds end on different state hashes" >&2; cat "$t" >&2; exit 1; }
echo "# medians over the rounds [p-steps/s], and B/A"
for th in $(awk '{ print $2 }' "$t" | sort -un); do
  ma=$(awk -v th="$th" '$1 == "A" && $2 == th { print $3 }' "$t" | sort -g | awk '{ v[NR] = $1 } END { print (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2) }')
  mb=$(awk -v th="$th" '$1 == "B" && $2 == th { print $3 }' "$t" | sort -g | awk '{ v[NR] = $1 } END { print (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2) }')
  awk -v th="$th" -v a="$ma" -v b="$mb" 'BEGIN { printf "threads %s: A %.4g, B %.4g, B/A %.3f\n", th, a, b, b / a }'
done
rm -f "$t" "$t.run"
