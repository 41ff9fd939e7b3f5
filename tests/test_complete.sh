#!/bin/sh
# test_complete.sh — the same command on a run folder that is already complete (a second
# runner that came after the first one finished, a requeued job that had ended): exit 0,
# "is complete ... nothing to do", and not one file of the folder is written, renamed or
# added. With its series.h5 gone, the same command puts the series back from the copy
# taken at the final checkpoint, and it equals the one that was lost.
# Usage: test_complete.sh DILATO SERIES_COMPARE
set -u
. "$(dirname "$0")/lib.sh"
BIN=${1:?usage: test_complete.sh DILATO SERIES_COMPARE}
CMP=${2:?usage: test_complete.sh DILATO SERIES_COMPARE}
dl_tmpdir; T=$dl_tmp
cat > "$T/s.cfg" <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
grains = { count = 150; seed = 5; };
container = { width = 8.0; };
deposition = { drag = 3.0; settle_ke = 1e-3; relax_steps = 300; batch = 40; };
cycling = { amplitude = 5e-3; steps_per_cycle = 400; cycles = 4; };
output = { snapshot_every = 1; checkpoint_every = 2; report_seconds = 100; };
CFG
# every file with its size, modification time and content hash
state() { (cd "$T/A" && find . -type f | LC_ALL=C sort | while read -r f; do
  printf '%s %s %s\n' "$f" "$(stat -c '%s %Y.%y' "$f")" "$(sha256sum < "$f" | cut -c1-16)"; done); }
"$BIN" run "$T/s.cfg" --out "$T/A" --threads 1 --quiet || fail "first run exited $?"
cp "$T/A/series.h5" "$T/series.ref.h5"
state > "$T/before"
sleep 1.1 # a file written again would show a later modification time
"$BIN" run "$T/s.cfg" --out "$T/A" --threads 1 > "$T/out" 2>&1 || { cat "$T/out" >&2; fail "the rerun exited $?"; }
grep -q "is complete: .* is at its end (step [0-9]*, cycle 4, 5 frames); nothing to do" "$T/out" ||
  { cat "$T/out" >&2; fail "no 'is complete ... nothing to do' message"; }
grep -q "dilato: done:" "$T/out" && { cat "$T/out" >&2; fail "the rerun ran the end again"; }
state > "$T/after"
diff "$T/before" "$T/after" >&2 || fail "the complete folder was touched"
echo "complete folder: $(grep -o 'is complete.*' "$T/out"); $(wc -l < "$T/after") files untouched"
rm "$T/A/series.h5"
"$BIN" run "$T/s.cfg" --out "$T/A" --threads 1 > "$T/out" 2>&1 || { cat "$T/out" >&2; fail "the rerun without series.h5 exited $?"; }
grep -q "series continued from" "$T/out" || { cat "$T/out" >&2; fail "series.h5 not put back from the copy"; }
"$CMP" "$T/series.ref.h5" "$T/A/series.h5" > "$T/cmp" 2>&1 || { cat "$T/cmp" >&2; fail "the series put back differs"; }
echo "without series.h5: put back from the checkpoint's copy; $(cat "$T/cmp")"
exit 0
