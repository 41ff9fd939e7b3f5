#!/bin/sh
# test_fulldisk.sh — a full disk on every path: the first checkpoint, the
# series creation, a series append, the series copy. A run with a fast-growing series
# (every cycle a frame with velocities and 3 sub-cycle frames, a checkpoint every cycle)
# is started on tmpfs file systems of 64 KiB to 1 MiB (six sizes: the series creation, the first and a later checkpoint run out of space). On each it must either finish
# or stop with exit 6 and a plain "no space" message that names the last good checkpoint
# (which must then exist and be valid) or says there is none yet — never a status >= 128,
# never a hang — and the folder it leaves, copied to a roomy disk and rerun with the same
# command, must finish with the final state bit-identical to a straight run (dilato
# diff) and the same series (series_compare: frame count, steps, every value). A series
# append refused for lack of space is also forced at chosen frames (DILATO_FAULT_SPACE).
# Needs root (mount -t tmpfs); skipped cleanly where mounting is not possible; always
# unmounts. Usage: test_fulldisk.sh DILATO SERIES_COMPARE
set -u
. "$(dirname "$0")/lib.sh"
BIN=${1:?usage: test_fulldisk.sh DILATO SERIES_COMPARE}
CMP=${2:?usage: test_fulldisk.sh DILATO SERIES_COMPARE}
dl_tmpdir; T=$dl_tmp
MNT="" # the tmpfs mounted now, unmounted at the end whatever happens
dl_cleanup='[ -z "$MNT" ] || umount "$MNT" 2>/dev/null'
mkdir -p "$T/m" || fail "cannot make $T/m"
mount -t tmpfs -o size=64k tmpfs "$T/m" 2>/dev/null ||
  dl_skip "mounting a tmpfs is not permitted here"
umount "$T/m"
cat > "$T/scene.cfg" <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
grains = { count = 240; seed = 7; };
container = { width = 10.0; };
deposition = { drag = 3.0; spin_drag = 3.0; settle_ke = 1e-3; relax_steps = 300; batch = 60; };
cycling = { amplitude = 5e-3; steps_per_cycle = 400; cycles = 8; };
output = { snapshot_every = 1; snapshot_subframes = 3; snapshot_velocities = true; checkpoint_every = 1;
           checkpoint_keep = 2; report_seconds = 100; };
CFG
"$BIN" run "$T/scene.cfg" --out "$T/straight" --threads 1 --quiet || fail "straight run exited $?"
final=$(ls "$T"/straight/restart/ckpt-*.h5 | tail -n 1)
nstop=0
for kib in 64 160 256 320 512 1024; do
  MNT="$T/m"
  mount -t tmpfs -o size=${kib}k tmpfs "$MNT" || fail "mount ${kib}k"
  "$BIN" run "$T/scene.cfg" --out "$MNT/o" --threads 1 --quiet 2> "$T/err"
  rc=$?
  [ $rc -lt 128 ] || { cat "$T/err" >&2; fail "${kib} KiB: dilato died with status $rc"; }
  [ $rc -eq 0 ] || [ $rc -eq 6 ] || { cat "$T/err" >&2; fail "${kib} KiB: exit $rc, expected 0 or 6"; }
  if [ $rc -eq 6 ]; then
    nstop=$((nstop + 1))
    grep -q "no space" "$T/err" || { cat "$T/err" >&2; fail "${kib} KiB: exit 6 without a 'no space' message"; }
    ls "$MNT"/o/restart/*.tmp > /dev/null 2>&1 && fail "${kib} KiB: a .tmp file was left"
    good=$(grep -o "the last good checkpoint is [^ ]*\.h5" "$T/err" | head -n 1 | sed 's/.* is //')
    if [ -n "$good" ]; then
      "$BIN" inspect "$good" > "$T/insp" 2>&1 && grep -q "checksums: *ok" "$T/insp" ||
        { cat "$T/err" "$T/insp" >&2; fail "${kib} KiB: the checkpoint the message names is not a good one"; }
      [ "$good" = "$(ls "$MNT"/o/restart/ckpt-*.h5 | tail -n 1)" ] ||
        { cat "$T/err" >&2; ls "$MNT"/o/restart >&2; fail "${kib} KiB: the message names $good, not the newest checkpoint"; }
    else
      grep -q "stopped before its first checkpoint" "$T/err" ||
        { cat "$T/err" >&2; fail "${kib} KiB: the message names no checkpoint and does not say there is none"; }
      ls "$MNT"/o/restart/ckpt-*.h5 > /dev/null 2>&1 && fail "${kib} KiB: a checkpoint exists that the message does not name"
    fi
  fi
  echo "${kib} KiB: exit $rc: $(grep -m1 -o 'no space[^;]*' "$T/err" | cut -c1-150) | $(grep -m1 -o 'The run stopped[^;]*' "$T/err" | cut -c1-140)"
  rm -rf "$T/roomy"
  cp -r "$MNT/o" "$T/roomy" 2>/dev/null || mkdir -p "$T/roomy"
  umount "$MNT"; MNT=""
  "$BIN" run "$T/scene.cfg" --out "$T/roomy" --threads 1 --quiet 2> "$T/err2" || {
    cat "$T/err2" >&2; fail "${kib} KiB: the rerun on a roomy disk exited $?"; }
  last=$(ls "$T"/roomy/restart/ckpt-*.h5 | tail -n 1)
  [ "$(basename "$last")" = "$(basename "$final")" ] || fail "${kib} KiB: rerun ended at $(basename "$last")"
  "$BIN" diff "$final" "$last" > "$T/diff" || { cat "$T/diff" >&2; fail "${kib} KiB: final state differs"; }
  "$CMP" "$T/straight/series.h5" "$T/roomy/series.h5" > "$T/cmp" 2>&1 || {
    cat "$T/cmp" >&2; fail "${kib} KiB: series differs from the straight run's"; }
done
# a series append that finds the disk full (DILATO_FAULT_SPACE=append:K, no tmpfs needed):
# the frame is refused before HDF5 writes any of it, the run stops with exit 6, the
# series stays readable and the rerun continues from the last checkpoint
for k in 1 13; do
  rm -rf "$T/ap"
  DILATO_FAULT_SPACE=append:$k "$BIN" run "$T/scene.cfg" --out "$T/ap" --threads 1 --quiet 2> "$T/err"
  rc=$?
  # frame 1 comes before the first checkpoint (cycle 1), frame 13 after the third
  if [ $k -eq 1 ]; then safe="stopped before its first checkpoint"; else safe="nothing is lost: the last good checkpoint is $T/ap/restart/ckpt-000000"; fi
  [ $rc -eq 6 ] && grep -q "no space left" "$T/err" && grep -q "$safe" "$T/err" ||
    { cat "$T/err" >&2; fail "append $k: exit $rc, or no '$safe'"; }
  "$CMP" "$T/ap/series.h5" "$T/ap/series.h5" > /dev/null 2>&1 || fail "append $k: the series is unreadable after the refused frame"
  "$BIN" run "$T/scene.cfg" --out "$T/ap" --threads 1 --quiet 2> "$T/err2" || { cat "$T/err2" >&2; fail "append $k: rerun exited $?"; }
  last=$(ls "$T"/ap/restart/ckpt-*.h5 | tail -n 1)
  "$BIN" diff "$final" "$last" > "$T/diff" || { cat "$T/diff" >&2; fail "append $k: final state differs"; }
  "$CMP" "$T/straight/series.h5" "$T/ap/series.h5" > "$T/cmp" 2>&1 || { cat "$T/cmp" >&2; fail "append $k: series differs"; }
  echo "append of frame $k refused: exit 6, series intact, rerun identical"
done
[ $nstop -ge 5 ] || fail "only $nstop of the sizes ran out of space: the test does not reach the full-disk paths"
echo "ok: $nstop full disks stopped cleanly, every folder resumed to the straight run's state and series"
exit 0
