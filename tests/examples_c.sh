#!/bin/sh
# examples_c.sh STEP BIN_DIR SOURCE_DIR WORK — the C examples of examples/c/ on tiny.cfg.
#   run:    run_cycles prints φ at cycles 0..4, 400 steps apart, φ plausible; run again on
#           the finished folder it runs nothing and prints the same last line.
#   branch: branch_run from that folder at ΔT = 1e-2 to cycle 8: it starts from the
#           source's final checkpoint (same step, same φ to the last printed digit), then
#           cycles 5..8; a folder without checkpoints is refused.
#   series: read_series gives back, frame by frame, the steps and φ the two runs printed.
set -u
. "$(dirname "$0")/lib.sh"
step=$1 bin=$2 src=$3 work=$4
dl_name="examples_c.sh $step"
# one folder for the three steps (each reads the one before): not emptied here
mkdir -p "$work" && cd "$work" || fail "cannot enter $work"
dl_work=$(pwd)
case $step in
run)
  rm -rf run run.txt
  "$bin/run_cycles" "$src/examples/c/tiny.cfg" run > run.txt || fail "run_cycles exited $?"
  cat run.txt
  awk 'NF != 6 || $1 != "cycle" || $2 != NR - 1 || $6 < 0.7 || $6 > 0.9 { bad = 1 }
       NR > 1 && $4 != s + 400 { bad = 1 } { s = $4 } END { exit bad || NR != 5 }' run.txt ||
    fail "expected cycles 0..4, 400 steps apart, 0.7 < phi < 0.9"
  "$bin/run_cycles" "$src/examples/c/tiny.cfg" run > again.txt || fail "run_cycles on the finished folder exited $?"
  [ "$(cat again.txt)" = "$(tail -1 run.txt)" ] || fail "the finished folder ran again: $(cat again.txt)"
  ;;
branch)
  [ -s run.txt ] || fail "no run.txt (examples_c_run first)"
  rm -rf branch branch.txt
  "$bin/branch_run" run branch 1e-2 8 > branch.txt || fail "branch_run exited $?"
  cat branch.txt
  last=$(tail -1 run.txt)
  head -1 branch.txt | grep -q "^branch from run/restart/ckpt-0*$(echo "$last" | cut -d' ' -f4)\.h5 step $(echo "$last" | cut -d' ' -f4) cycle 4 (source amplitude 0.005)$" ||
    fail "not branched from the source's final checkpoint"
  [ "$(sed -n 2p branch.txt)" = "$last" ] || fail "the branch does not start from the source's state"
  tail -n +2 branch.txt | awk '$2 != NR + 3 { bad = 1 } NR > 1 && $4 != s + 400 { bad = 1 } { s = $4 } END { exit bad || NR != 5 }' ||
    fail "expected cycles 4..8, 400 steps apart"
  mkdir -p empty
  "$bin/branch_run" empty nobranch 1e-2 8 > /dev/null 2> err.txt && fail "a folder without checkpoints was accepted"
  grep -q "branch_run: ." err.txt || fail "no message for a folder without checkpoints"
  ;;
series)
  for r in run branch; do
    "$bin/read_series" "$r/series.h5" > "series-$r.txt" || fail "read_series $r exited $?"
    cat "series-$r.txt"
    grep -q "^$r/series.h5: 5 frames, 150 grains, width 8, " "series-$r.txt" || fail "$r: header"
    # frame f: the step and phi of the f-th cycle line the run printed, grains in both halves
    grep '^cycle' "$r.txt" | tail -5 > "cycles-$r.txt"
    tail -n +2 "series-$r.txt" | paste -d' ' - "cycles-$r.txt" |
      awk '{ k = $13 == "contacts" ? 8 : 0 } # the contacts fields, when the series has them
           $4 "" != $(16 + k) "" || $8 "" != $(18 + k) "" || $6 "" != $(14 + k) "" || $12 < 1 || $12 > 149 { print; bad = 1 }
           END { exit bad || NR != 5 }' || fail "$r: the series differs from what the run printed"
    # the contact network: contacts in every frame; in the first (the settled column) the
    # container carries the column's weight (floor and side walls: support = weight to 5 %;
    # the 400-step cycles at 27 Delta T_c then lift it off, support falls towards 0)
    [ $r = run ] || continue # the branch's scene writes no contact network
    tail -n +2 "series-$r.txt" | awk '$13 != "contacts" || $14 < 1 { print; bad = 1 }
      NR == 1 && ($14 < 150 || $18 / $20 < 0.95 || $18 / $20 > 1.05) { print; bad = 1 }
      END { exit bad || NR != 5 }' || fail "$r: the contact network of the series is not the column's"
  done
  ;;
*) fail "unknown step" ;;
esac
echo "examples_c.sh $step: ok"
