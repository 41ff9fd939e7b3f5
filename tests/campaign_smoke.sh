#!/bin/sh
# campaign_smoke.sh — study/paper-scale/campaign.sh on tiny stand-in sweeps
# (tests/campaign/: two 100-grain depositions, four branches of them; one deposition and
# one branch at another width; a variant of them).
# start → stop while branches run (every running point checkpoints, exit 75) → start again
# → every point done; the branches waited for their deposition and name it in their
# provenance; a branch stopped and resumed by the campaign ends bit-identical to the same
# scene run straight outside it; status reports every point done and nothing left.
# Usage: campaign_smoke.sh PATH/TO/BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "$0")/lib.sh"
B=${1:?usage: campaign_smoke.sh BUILD_DIR SOURCE_DIR}
SRC=${2:?usage: campaign_smoke.sh BUILD_DIR SOURCE_DIR}
dl_tmpdir; W=$dl_tmp
C="$W/campaign"
export PLAN="deposit default deposit-widths widths" CONFIG="$SRC/tests/campaign" PREBUILT="$B" NICE=0
drv="$SRC/study/paper-scale/campaign.sh"
sh "$drv" start "$C" > "$W/start1.txt" 2>&1 || fail "start: $(cat "$W/start1.txt")"
# wait until a branch has written a checkpoint, then stop
i=0
until ls "$C"/runs/default/points/p00*/restart/ckpt-*.h5 > /dev/null 2>&1; do
  sleep 0.2; i=$((i + 1)); [ $i -lt 600 ] || fail "no branch checkpoint after 120 s: $(cat "$C/campaign.log")"
done
sh "$drv" stop "$C" > "$W/stop.txt" 2>&1 || fail "stop: $(cat "$W/stop.txt")"
grep -q "exit 75" "$C/campaign.log" || echo "note: every point had finished before the stop"
stopped=$(grep -c "exit 75" "$C/campaign.log")
sh "$drv" start "$C" > "$W/start2.txt" 2>&1 || fail "restart: $(cat "$W/start2.txt")"
i=0
while [ -s "$C/campaign.pid" ] && kill -0 "$(cat "$C/campaign.pid")" 2>/dev/null; do
  sleep 0.5; i=$((i + 1)); [ $i -lt 600 ] || fail "campaign not done after 300 s"
done
sh "$drv" status "$C" > "$W/status.txt" 2>&1 || fail "status: $(cat "$W/status.txt")"
[ "$(grep -c ' done$' "$W/status.txt")" = 8 ] || fail "not every point done: $(cat "$W/status.txt")"
grep -q "^left: 0 particle-steps" "$W/status.txt" || fail "status: work left: $(tail -1 "$W/status.txt")"
for p in 0 1 2 3; do
  pd="$C/runs/default/points/p00$p"
  [ "$(cut -d' ' -f1 "$pd/exit")" = 0 ] || fail "p00$p exit $(cat "$pd/exit")"
  want=p000; [ $p -ge 2 ] && want=p001
  last=$(ls "$pd"/restart/ckpt-*.h5 | tail -n 1)
  "$B/dilato" inspect "$last" | grep -q "^# dilato branch: from \".*/runs/deposit/points/$want/restart/ckpt-" ||
    fail "p00$p does not branch from deposit $want"
done
# the first branch again, straight, outside the campaign: the same final state
p0="$C/runs/default/points/p000"
"$B/dilato" run "$p0/scene.cfg" --out "$W/straight" --threads 1 --quiet || fail "straight run exited $?"
a=$(ls "$p0"/restart/ckpt-*.h5 | tail -n 1); b=$(ls "$W"/straight/restart/ckpt-*.h5 | tail -n 1)
"$B/dilato" diff "$a" "$b" > "$W/diff.txt" || fail "campaign point differs from a straight run: $(cat "$W/diff.txt")"
echo "campaign: 8 points done ($stopped stopped by SIGTERM and resumed), branches name their source, p000 equals a straight run"
# the figures of a campaign (study/paper-scale/figures/run.sh --campaign): every finished point of the
# default sweep analysed, two of the same amplitude kept apart, the width run in Fig. 2(d),
# five PNGs
if command -v gnuplot > /dev/null; then
  sh "$SRC/study/paper-scale/figures/run.sh" --campaign "$C" "$B" "$W/fig" > "$W/fig.txt" 2>&1 || fail "figures --campaign: $(tail -20 "$W/fig.txt")"
  grep -q "4 finished runs: dT1e-3 dT4e-3 dT1e-3-p002 dT4e-3-p003" "$W/fig.txt" || fail "figures --campaign: runs: $(grep finished "$W/fig.txt")"
  for k in 1 2 3 4 5; do
    [ "$(head -c 4 "$W/fig/png/fig$k.png" 2>/dev/null | od -An -c | tr -d ' ')" = "211PNG" ] || fail "figures --campaign: fig$k.png missing"
  done
  grep -q "finished width runs: L8 " "$W/fig.txt" || fail "figures --campaign: width runs: $(grep width "$W/fig.txt")"
  awk -F'\t' '$1 == "L8" && $3 == 8 && $4 == 130 { f = 1 } END { exit !f }' "$W/fig/analysis/widths/profile_summary.tsv" ||
    fail "figures --campaign: the width run is not profiled: $(cat "$W/fig/analysis/widths/profile_summary.tsv")"
  grep -q "title 'the campaign widths sweep'" "$W/fig/gp/fig2.gp" || fail "figures --campaign: Fig. 2(d) lacks the widths sweep"
  grep -q "N = 100, L = 6" "$W/fig/gp/fig1.gp" || fail "figures --campaign: scale not read from the campaign: $(grep -m1 multiplot "$W/fig/gp/fig1.gp")"
  echo "campaign: figures of the campaign drawn"
else
  echo "campaign: gnuplot not found: figures --campaign not checked"
fi
# a variant (VARIANT at the first start): its sweep files replace the folder's, its plan is
# the default plan, and a later start cannot switch it
V="$W/variant"
env -u PLAN VARIANT=variant sh "$drv" prepare "$V" > "$W/variant.txt" 2>&1 || fail "variant prepare: $(cat "$W/variant.txt")"
env -u PLAN sh "$drv" status "$V" > "$W/vstatus.txt" 2>&1 || fail "variant status: $(cat "$W/vstatus.txt")"
grep -q "^variant: variant (plan: deposit-widths widths" "$W/vstatus.txt" || fail "variant status: $(head -3 "$W/vstatus.txt")"
[ "$(grep -c ' pending$' "$W/vstatus.txt")" = 2 ] && ! grep -q '^default/' "$W/vstatus.txt" ||
  fail "variant: not the variant plan's two points: $(cat "$W/vstatus.txt")"
grep -q "^deposit-widths/p000 *110 " "$W/vstatus.txt" || fail "variant: deposition not the variant's: $(cat "$W/vstatus.txt")"
grep -q "width = 7.0;" "$V/runs/widths/points/p000/scene.cfg" || fail "variant: branch not the variant's"
if env -u PLAN VARIANT=other sh "$drv" prepare "$V" > "$W/vother.txt" 2>&1; then fail "variant switched at a later start"; fi
grep -q "set up as variant 'variant', not VARIANT=other" "$W/vother.txt" || fail "variant switch: $(cat "$W/vother.txt")"
PLAN="deposit-widths widths default" sh "$drv" status "$V" > "$W/vplan.txt" 2>&1 || fail "status, sweep not laid out: $(cat "$W/vplan.txt")"
grep -q "^default/\* *not laid out yet" "$W/vplan.txt" || fail "status: a sweep not laid out is not named: $(cat "$W/vplan.txt")"
grep -q "^variant:" "$W/status.txt" && fail "status names a variant the campaign does not have"
echo "campaign: a variant's sweeps and plan laid out; switching it refused"
echo "campaign_smoke: all passed"
