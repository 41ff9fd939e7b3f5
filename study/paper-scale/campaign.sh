#!/bin/sh
# campaign.sh — every paper-scale run behind Figs. 1-5 (docs/paper-scale.md), as one campaign
# that survives interruptions.
#   study/paper-scale/campaign.sh start  [DIR]   build (first start), then run in the background
#   study/paper-scale/campaign.sh status [DIR]   each point's cycles, state; ETA of the whole
#   study/paper-scale/campaign.sh stop   [DIR]   SIGTERM: every running point checkpoints
#   study/paper-scale/campaign.sh run    [DIR]   the scheduler in the foreground (start uses it)
# DIR defaults to $DILATO_CAMPAIGN, else $HOME/dilato-campaign: a folder outside the work tree.
# At its first start the campaign copies the committed sources of this checkout (git archive
# HEAD) to DIR/src, builds them into DIR/build and records the commit in DIR/COMMIT: later
# changes to the work tree never mix into a running campaign (a new campaign folder picks them
# up). The sweep files of this folder are copied to DIR/config the same way.
# Points run two at a time with one thread each (JOBS, THREADS override), in the order of
# PLAN below: the depositions, the accuracy study, the default family, the Fig. 1c families,
# the widths. One point that runs long (the k_t 100 family: S = 75000) finishes sooner on
# both cores: JOBS=1 THREADS=2. A branch waits until the deposition it starts from is done. Each point is a
# sweep point folder (docs/sweep.md): `dilato sweep status DIR/runs/NAME` works on it too.
# SIGTERM (stop) makes every running point checkpoint and exit 75; `start` again continues
# every point from its newest checkpoint, bit-identically.
# VARIANT (first start only) runs the campaign at another, stated scale: the sweep files of
# the subfolder VARIANT of this folder (narrow/: the k_n 1e4 family, which cannot be deposited
# at L = 30) replace or add to these in DIR/config, and its file `plan` is the default PLAN.
# For tests: PLAN (the order, below), CONFIG (a folder of sweep files instead of this one)
# and PREBUILT (a build folder to use instead of building HEAD) may be set at the first start.
set -u
cmd=${1:-status}
dir=${2:-${DILATO_CAMPAIGN:-$HOME/dilato-campaign}}
here=$(cd "$(dirname "$0")" && pwd)
JOBS=${JOBS:-2}
THREADS=${THREADS:-1}
NICE=${NICE:-10}   # the campaign yields to interactive work on a shared machine
# the order points are taken in: SWEEP, or SWEEP:A-B for its points A..B (index rows)
# (the accuracy study one amplitude at a time: reference, S = 75000, the two other packings,
# dt = t_c/20 at 3 Delta T_c first, so that its comparison is complete as early as possible)
DEFAULT_PLAN="deposit:0-2 accuracy-S:0-1 accuracy-packings:0-0 accuracy-packings:2-2 accuracy-dt:0-0 accuracy-S:2-3 accuracy-packings:1-1 accuracy-packings:3-3 accuracy-dt:1-1 default deposit:3-4 deposit:6-7 family-kt3300 family-kt100 deposit-widths widths family-mu"
# (not in the default plan: `deposit` p005 and `family-kn1e4`. With k_n = 1e4 the column's
# own weight presses floor contacts past the simulator's overlap limit of 0.25 d during the
# deposition — max overlap 0.028 d at k_n = 1e5, ten times that here — and the run stops
# there; docs/paper-scale.md, claim 4. PLAN="deposit:5-5 family-kn1e4" runs them anyway;
# VARIANT=narrow in another folder runs the family at half the width, with a control.)

die() { echo "campaign: $*" >&2; exit 1; }

# PLAN if set, else the plan of the campaign's variant (DIR/config/plan), else DEFAULT_PLAN
plan() {
  if [ -n "${PLAN:-}" ]; then echo "$PLAN"
  elif [ -f "$dir/config/plan" ]; then grep -v '^[[:space:]]*#' "$dir/config/plan"
  else echo "$DEFAULT_PLAN"; fi
}

# DIR/config: the sweep files of $1, then those of its subfolder VARIANT over them
copy_config() {
  rm -rf "$dir/config" && cp -r "$1" "$dir/config" || die "cannot copy $1 to $dir/config"
  [ -n "${VARIANT:-}" ] || return 0
  [ -d "$1/$VARIANT" ] || die "VARIANT=$VARIANT: no folder $1/$VARIANT"
  cp "$1/$VARIANT"/* "$dir/config/" && echo "$VARIANT" > "$dir/VARIANT" ||
    die "cannot copy $1/$VARIANT to $dir/config"
}

setup() {
  mkdir -p "$dir" || die "cannot create $dir"
  dir=$(cd "$dir" && pwd)
  if [ ! -x "$dir/build/dilato" ] && [ -n "${PREBUILT:-}" ]; then
    # tests: a build folder of this checkout instead of a build of HEAD
    [ -x "$PREBUILT/dilato" ] || die "PREBUILT=$PREBUILT has no dilato"
    mkdir -p "$dir/build" && ln -sf "$(cd "$PREBUILT" && pwd)/dilato" "$dir/build/dilato"
    echo "prebuilt $("$PREBUILT/dilato" --version | cut -d' ' -f2-) $(date -u '+%F %T') UTC" > "$dir/COMMIT"
    copy_config "${CONFIG:-$here}"
  fi
  if [ ! -x "$dir/build/dilato" ]; then
    repo=$(git -C "$here" rev-parse --show-toplevel 2>/dev/null) || die "$here is not in a git checkout"
    commit=$(git -C "$repo" rev-parse HEAD)
    case "$dir" in "$repo"|"$repo"/*) die "$dir is inside the work tree $repo: choose a folder outside it";; esac
    echo "campaign: first start: building commit $commit into $dir/build"
    rm -rf "$dir/src" && mkdir -p "$dir/src"
    git -C "$repo" archive HEAD | tar -x -C "$dir/src" || die "git archive failed"
    cmake -S "$dir/src" -B "$dir/build" -DCMAKE_BUILD_TYPE=Release > "$dir/build.log" 2>&1 &&
      cmake --build "$dir/build" -j2 --target dilato_cli >> "$dir/build.log" 2>&1 ||
      die "build failed: see $dir/build.log"
    git -C "$repo" status --porcelain | grep -q . && dirty=" (the work tree had uncommitted changes, not included)" || dirty=""
    echo "$commit $(date -u '+%F %T') UTC$dirty" > "$dir/COMMIT"
    copy_config "${CONFIG:-$dir/src/study/paper-scale}"
  fi
  # a later start cannot change the variant: its points and plan are laid out already
  was=$(cat "$dir/VARIANT" 2>/dev/null)
  [ -z "${VARIANT:-}" ] || [ "$VARIANT" = "$was" ] ||
    die "$dir was set up as variant '${was:-none}', not VARIANT=$VARIANT: use another folder"
  bin="$dir/build/dilato"
  mkdir -p "$dir/runs"
}

sweeps() { for s in $(plan); do echo "${s%%:*}"; done | awk '!seen[$0]++'; }

expand_all() {
  for s in $(sweeps); do
    "$bin" sweep expand "$dir/config/$s.sweep" --out "$dir/runs/$s" > /dev/null || die "cannot expand $s.sweep"
  done
}

# The point folders in plan order.
points() {
  for e in $(plan); do
    s=${e%%:*}; r=${e#"$s"}; r=${r#:}
    lo=${r%-*}; hi=${r#*-}; [ -z "$r" ] && lo=0 && hi=1000000000
    [ -f "$dir/runs/$s/index.tsv" ] || continue   # not laid out yet (status before a start)
    tail -n +2 "$dir/runs/$s/index.tsv" | awk -F'\t' -v lo="$lo" -v hi="$hi" -v d="$dir/runs/$s" \
      'NR - 1 >= lo && NR - 1 <= hi { print d "/" $2 }'
  done
}

# An integer setting of a point's scene (the first `KEY = N;` outside comments).
setting() { grep -v '^[[:space:]]*#' "$1/scene.cfg" | sed -n "s/^[[:space:]]*$2 = \([0-9]*\);.*/\1/p" | head -1; }

exit_code() { [ -s "$1/exit" ] && cut -d' ' -f1 "$1/exit" || echo ""; }

# The run folder a point branches from ("" for a deposition).
source_of() { sed -n 's/^[[:space:]]*from[[:space:]]*=[[:space:]]*"\([^"]*\)".*/\1/p' "$1/scene.cfg" | head -1; }

# A worker: claims the first point that is neither done, failed in this run, nor claimed,
# whose source (if any) is done; runs it; repeats. Waits while points wait for a source.
worker() {
  pid=""
  trap 'stop=1; [ -n "$pid" ] && kill -TERM $pid 2>/dev/null' TERM INT
  stop=0
  while [ $stop = 0 ]; do
    picked=""; waiting=0
    for p in $(points); do
      [ "$(exit_code "$p")" = 0 ] && continue
      [ -e "$p/.failed-this-run" ] && continue
      src=$(source_of "$p")
      if [ -n "$src" ] && [ "$(exit_code "$src")" != 0 ]; then
        [ -e "$src/.failed-this-run" ] && { touch "$p/.failed-this-run"; continue; }
        waiting=1; continue
      fi
      mkdir "$p/.claim" 2>/dev/null || continue
      # another worker may have finished it between the test above and the claim
      if [ "$(exit_code "$p")" = 0 ]; then rmdir "$p/.claim"; continue; fi
      picked=$p; break
    done
    if [ -z "$picked" ]; then
      [ $waiting = 1 ] && { sleep 20; continue; }
      return 0
    fi
    echo "=== $(date '+%F %T') campaign run on $(hostname) ($(cat "$dir/COMMIT"))" >> "$picked/run.log"
    nice -n "$NICE" "$bin" run "$picked/scene.cfg" --out "$picked" --threads "$THREADS" >> "$picked/run.log" 2>&1 &
    pid=$!
    echo "local $pid $(hostname) $(date +%s)" > "$picked/running"
    [ $stop = 1 ] && kill -TERM $pid 2>/dev/null
    while kill -0 $pid 2>/dev/null; do wait $pid; done
    wait $pid; rc=$?
    pid=""
    rm -f "$picked/running"
    echo "$rc $(date +%s) local" > "$picked/exit"
    echo "campaign: $(date '+%F %T') ${picked#$dir/runs/}: exit $rc"
    [ $rc != 0 ] && [ $rc != 75 ] && touch "$picked/.failed-this-run"
    rmdir "$picked/.claim"
    [ $rc = 75 ] && return 75
  done
  return 75
}

case "$cmd" in
prepare) # build and lay out the point folders, run nothing
  setup
  expand_all
  echo "campaign: prepared $dir ($(points | wc -l) points)"
  ;;
start)
  setup
  if [ -s "$dir/campaign.pid" ] && kill -0 "$(cat "$dir/campaign.pid")" 2>/dev/null; then
    echo "campaign: already running (pid $(cat "$dir/campaign.pid")) in $dir"; exit 0
  fi
  expand_all
  # the scheduler runs from a copy: a shell reads its script as it goes, so an edit of the
  # checkout's script must not reach a running scheduler (it does at the next start)
  cp "$0" "$dir/scheduler.sh"
  setsid nohup sh "$dir/scheduler.sh" run "$dir" >> "$dir/campaign.log" 2>&1 < /dev/null &
  sleep 1
  echo "campaign: running in $dir (pid $(cat "$dir/campaign.pid" 2>/dev/null)); log $dir/campaign.log"
  echo "campaign: '$0 status $dir' shows progress; '$0 stop $dir' checkpoints and stops"
  ;;
run)
  setup
  echo $$ > "$dir/campaign.pid"
  echo "campaign: $(date '+%F %T') scheduler started: $JOBS points at a time, $THREADS thread(s) each, commit $(cat "$dir/COMMIT")"
  for p in $(points); do rm -rf "$p/.claim" "$p/.failed-this-run"; done
  trap 'for w in $workers; do kill -TERM $w 2>/dev/null; done' TERM INT
  workers=""
  j=0
  while [ $j -lt "$JOBS" ]; do worker & workers="$workers $!"; j=$((j + 1)); sleep 2; done
  for w in $workers; do while kill -0 $w 2>/dev/null; do wait $w; done; done
  rm -f "$dir/campaign.pid"
  echo "campaign: $(date '+%F %T') scheduler stopped"
  ;;
stop)
  [ -s "$dir/campaign.pid" ] || die "no campaign running in $dir"
  pid=$(cat "$dir/campaign.pid")
  kill -TERM "$pid" 2>/dev/null || die "cannot signal the scheduler (pid $pid)"
  # and every running point directly (the scheduler forwards it too)
  for p in "$dir"/runs/*/points/*; do
    [ -s "$p/running" ] && kill -TERM "$(cut -d' ' -f2 "$p/running")" 2>/dev/null
  done
  echo "campaign: SIGTERM sent; running points checkpoint and stop"
  i=0; while kill -0 "$pid" 2>/dev/null && [ $i -lt 120 ]; do sleep 1; i=$((i + 1)); done
  kill -0 "$pid" 2>/dev/null && die "still running after 120 s (pid $pid)" || echo "campaign: stopped"
  ;;
status)
  [ -x "$dir/build/dilato" ] || die "no campaign in $dir (start one with '$0 start $dir')"
  bin="$dir/build/dilato"
  echo "campaign $dir: commit $(cat "$dir/COMMIT")"
  [ -s "$dir/VARIANT" ] && echo "variant: $(cat "$dir/VARIANT") (plan: $(plan | tr '\n' ' ' | sed 's/ *$//'))"
  if [ -s "$dir/campaign.pid" ] && kill -0 "$(cat "$dir/campaign.pid")" 2>/dev/null; then
    echo "scheduler: running (pid $(cat "$dir/campaign.pid"))"
  else
    echo "scheduler: not running"
  fi
  # per point: cycles done / total, grains, steps per cycle, state; then the ETA from the
  # particle-steps left and the rate of the last progress lines of the running points
  left=0
  printf '%-28s %7s %6s %6s %10s  %s\n' point grains S cycles wall state
  for s in $(sweeps); do
    [ -f "$dir/runs/$s/index.tsv" ] || printf '%-28s %s\n' "$s/*" "not laid out yet: the next start lays it out (not in the ETA)"
  done
  for p in $(points); do
    name=${p#$dir/runs/}; name=${name%/points/*}/${p##*/}
    S=$(setting "$p" steps_per_cycle)
    C=$(setting "$p" cycles)
    n=$(setting "$p" count)
    src=$(source_of "$p"); [ -z "$n" ] && [ -n "$src" ] && n=$(setting "$src" count)
    done_c=$(grep -o 'cycle [0-9]*/' "$p/run.log" 2>/dev/null | tail -1 | tr -dc 0-9)
    [ -z "$done_c" ] && done_c=0
    rc=$(exit_code "$p")
    if [ "$rc" = 0 ]; then state=done; done_c=$C
    elif [ -e "$p/running" ] && kill -0 "$(cut -d' ' -f2 "$p/running")" 2>/dev/null; then state=running
    elif [ -n "$rc" ] && [ "$rc" != 75 ]; then state="failed (exit $rc)"
    elif [ -n "$rc" ]; then state=stopped
    else state=pending; fi
    wall=$(grep -o 'done: .* s wall' "$p/run.log" 2>/dev/null | tail -1 | sed 's/.*step [0-9]*, \([0-9.]*\) s wall/\1/')
    [ -z "$wall" ] && wall=-
    printf '%-28s %7s %6s %6s %10s  %s\n' "$name" "$n" "$S" "$done_c/$C" "$wall" "$state"
    [ "$rc" = 0 ] || left=$(awk -v l="$left" -v n="$n" -v s="$S" -v c="$C" -v d="$done_c" 'BEGIN { printf "%.0f", l + n * s * (c - d) }')
  done
  rate=$(for p in $(points); do [ -e "$p/running" ] && grep -o '[0-9.e+]* p-steps/s' "$p/run.log" | tail -1; done |
    awk '{ s += $1; k++ } END { if (k) printf "%.4g", s; else print 0 }')
  [ "$rate" = 0 ] && rate=$(awk -v j="$JOBS" 'BEGIN { print 5e7 * j }') && note=" (no point running: assumed 5e7 p-steps/s per point)" || note=""
  awk -v l="$left" -v r="$rate" -v note="$note" 'BEGIN { t = l / r; printf "left: %.3g particle-steps at %.3g p-steps/s: ETA %d h %02d min%s\n", l, r, t / 3600, (t % 3600) / 60, note }'
  ;;
*) echo "usage: $0 start|status|stop|run [DIR]" >&2; exit 2 ;;
esac
