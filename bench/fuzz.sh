#!/bin/sh
# bench/fuzz.sh — a bounded libFuzzer run of each fuzz target (tests/fuzz/): the scene
# parser, the checkpoint reader and the snapshot-series reader, about a minute each
# (FUZZ_SECONDS), with ASan + UBSan + LeakSanitizer. Prints, per target, the inputs
# tried, the corpus size and the crashes (reproducers land in build-fuzz/artifacts/;
# replay one with build-fuzz/tests/fuzz/fuzz_T FILE, and add it to tests/fuzz/corpus_T/
# once fixed so ctest replays it). Exit status 1 if anything crashed.
#   sh bench/fuzz.sh [BUILD_DIR]     (default build-fuzz; built with clang-14 if missing)
set -u
cd "$(dirname "$0")/.."
BD=${1:-build-fuzz}
SECS=${FUZZ_SECONDS:-60}
CC=${CC:-clang-14}
if [ ! -x "$BD/tests/fuzz/fuzz_scene" ] || [ ! -x "$BD/tests/fuzz/fuzz_checkpoint" ] || [ ! -x "$BD/tests/fuzz/fuzz_series" ]; then
  CC=$CC cmake -S . -B "$BD" -DDILATO_FUZZ=ON -DCMAKE_BUILD_TYPE=Debug -DCMAKE_C_FLAGS_DEBUG="-O1 -g" >/dev/null || exit 1
  cmake --build "$BD" -j1 --target fuzz_scene fuzz_checkpoint fuzz_series >/dev/null || exit 1
fi
mkdir -p "$BD/artifacts"
export DILATO_FUZZ_BASEDIR="$PWD/tests/fuzz/corpus_scene"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/tests/fuzz/lsan.supp}
total_crash=0
printf '%-11s %10s %10s %8s %8s\n' target inputs exec/s corpus crashes
for t in scene checkpoint series; do
  work="$BD/corpus_work_$t"
  mkdir -p "$work"
  cp -n tests/fuzz/corpus_$t/* "$work"/ 2>/dev/null
  [ "$t" = scene ] && cp -n tests/scenes/corpus/* "$work"/ 2>/dev/null
  before=$(ls "$BD/artifacts" | grep -c "^$t-" )
  log="$BD/fuzz_$t.log"
  "$BD/tests/fuzz/fuzz_$t" "$work" -max_total_time="$SECS" -timeout=20 -rss_limit_mb=2048 \
    -max_len=262144 -print_final_stats=1 -artifact_prefix="$BD/artifacts/$t-" -close_fd_mask=3 \
    >"$log" 2>&1
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  eps=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  after=$(ls "$BD/artifacts" | grep -c "^$t-")
  crashes=$((after - before))
  total_crash=$((total_crash + crashes))
  printf '%-11s %10s %10s %8s %8s\n' "$t" "${runs:-?}" "${eps:-?}" "$(ls "$work" | wc -l)" "$crashes"
done
echo "machine: $(uname -m), $(nproc) cores; commit $(git rev-parse --short HEAD 2>/dev/null); ${SECS} s per target"
[ $total_crash -eq 0 ]
