#!/bin/sh
# sweep_plan_campaign.sh — a campaign folder of study/paper-scale/campaign.sh carried over
# to `dilato sweep plan`, on tiny stand-in sweeps (two depositions, three branches of them):
# campaign.sh starts the campaign and is stopped while a branch runs; then the plan —
# copied into the campaign's configuration, pinned from the campaign's own build — lays out
# the same points (not one scene.cfg changes), skips those the campaign finished, resumes
# the stopped ones and runs the rest; every point ends done, a resumed branch equal to a
# straight run of its scene.
# Usage: sweep_plan_campaign.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "$0")/lib.sh"
B=${1:?usage: sweep_plan_campaign.sh BUILD_DIR SOURCE_DIR}
SRC=${2:?usage: sweep_plan_campaign.sh BUILD_DIR SOURCE_DIR}
export HDF5_USE_FILE_LOCKING=FALSE
dl_tmpdir; W=$dl_tmp
C="$W/campaign"
K="$W/config"
mkdir -p "$K"
cat > "$K/deposit.cfg" <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
grains = { count = 100; seed = 1; };
container = { width = 6.0; };
deposition = { drag = 3.0; settle_ke = 1e-3; relax_steps = 200; batch = 25; };
cycling = { amplitude = 0.0; steps_per_cycle = 300; cycles = 0; };
output = { checkpoint_every = 0; checkpoint_minutes = 0; report_seconds = 0.2; };
CFG
cat > "$K/branch.cfg" <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "dilation"];
grains = { from = "../runs/deposit/points/p000"; };
container = { width = 6.0; };
cycling = { amplitude = 2e-3; steps_per_cycle = 300; cycles = 60; };
output = { snapshot_every = 1; checkpoint_every = 5; checkpoint_minutes = 0; report_seconds = 0.2; };
CFG
printf 'base = "deposit.cfg";\nvary = ( { key = "grains.seed"; values = [1, 2]; } );\n' > "$K/deposit.sweep"
cat > "$K/default.sweep" <<'CFG'
base = "branch.cfg";
mode = "zip";
vary = ( { key = "grains.from"; values = ["../runs/deposit/points/p000", "../runs/deposit/points/p001",
                                          "../runs/deposit/points/p000"]; },
         { key = "cycling.amplitude"; values = [1e-3, 4e-3, 3e-3]; } );
CFG
# the plan of the same campaign: what campaign.sh runs with PLAN="deposit default"
cat > "$K/campaign.plan" <<'CFG'
jobs = 2;
sweeps = ( { sweep = "deposit.sweep"; }, { sweep = "default.sweep"; after = ["deposit"]; } );
CFG
drv="$SRC/study/paper-scale/campaign.sh"
PLAN="deposit default" CONFIG="$K" PREBUILT="$B" NICE=0 sh "$drv" start "$C" > "$W/start.txt" 2>&1 ||
  fail "campaign.sh start: $(cat "$W/start.txt")"
i=0
until ls "$C"/runs/default/points/p00*/restart/ckpt-*.h5 > /dev/null 2>&1; do
  sleep 0.2; i=$((i + 1)); [ $i -lt 300 ] || fail "no branch checkpoint after 60 s: $(cat "$C/campaign.log")"
done
sh "$drv" stop "$C" > "$W/stop.txt" 2>&1 || fail "campaign.sh stop: $(cat "$W/stop.txt")"
grep -q "exit 75" "$C/campaign.log" || fail "campaign.sh stopped no running branch: $(cat "$C/campaign.log")"
find "$C/runs" -name scene.cfg | sort | xargs md5sum > "$W/scenes.md5"

# carry over: the plan in the campaign's configuration, pinned from the campaign's build
"$B/dilato" sweep plan pin "$C/config/campaign.plan" --from "$C/build" > "$W/pin.txt" 2>&1 || fail "pin: $(cat "$W/pin.txt")"
"$B/dilato" sweep plan run "$C/config/campaign.plan" --out "$C" > "$W/plan.txt" 2>&1 || fail "plan run exited $?: $(cat "$W/plan.txt")"
find "$C/runs" -name scene.cfg | sort | xargs md5sum | cmp -s - "$W/scenes.md5" || fail "the plan changed a point's scene"
grep -q "done now, [1-9] done before" "$W/plan.txt" || fail "the plan did not skip the points campaign.sh finished: $(cat "$W/plan.txt")"
"$B/dilato" sweep plan status "$C/config/campaign.plan" --out "$C" > "$W/status.txt" 2>&1 || fail "plan status"
grep -q "^5 points: 0 pending, 0 running, 0 stopped, 5 done, 0 failed; nothing left to run$" "$W/status.txt" ||
  fail "status after the plan: $(cat "$W/status.txt")"
resumed=""
for p in p000 p001 p002; do grep -q "resuming from" "$C/runs/default/points/$p/run.log" && resumed=$p; done
[ -n "$resumed" ] || fail "no branch stopped by campaign.sh resumed under the plan"
pd="$C/runs/default/points/$resumed"
"$B/dilato" run "$pd/scene.cfg" --out "$W/straight" --threads 1 --quiet || fail "straight run exited $?"
a=$(ls "$pd"/restart/ckpt-*.h5 | tail -n 1); b=$(ls "$W"/straight/restart/ckpt-*.h5 | tail -n 1)
"$B/dilato" diff "$a" "$b" > "$W/diff.txt" || fail "default/$resumed differs from a straight run: $(cat "$W/diff.txt")"
echo "ok: a campaign.sh folder stopped mid-run continued by the plan (same scenes, finished points skipped, default/$resumed resumed and exact)"
exit 0
