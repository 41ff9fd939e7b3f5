#!/bin/sh
# test_resume_out.sh — `dilato resume CKPT --out NEWDIR`: the resumed run
# appends to NEWDIR/series.h5, so the frames the checkpoint covers are carried over from
# the run folder it belongs to; the series then equals that of a run that never moved
# (series_compare). Without any series holding them, it exits 1 saying what to copy and
# creates nothing.  Usage: test_resume_out.sh DILATO SERIES_COMPARE
set -u
. "$(dirname "$0")/lib.sh"
BIN=${1:?usage: test_resume_out.sh DILATO SERIES_COMPARE}
CMP=${2:?usage: test_resume_out.sh DILATO SERIES_COMPARE}
dl_tmpdir; T=$dl_tmp
cat > "$T/s.cfg" <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
grains = { count = 240; seed = 7; };
container = { width = 10.0; };
deposition = { drag = 3.0; spin_drag = 3.0; settle_ke = 1e-3; relax_steps = 300; batch = 60; };
cycling = { amplitude = 5e-3; steps_per_cycle = 400; cycles = 6; };
output = { snapshot_every = 1; checkpoint_every = 2; checkpoint_keep = 2; report_seconds = 100; };
CFG
"$BIN" run "$T/s.cfg" --out "$T/A" --threads 1 --quiet || fail "straight run exited $?"
"$BIN" run "$T/s.cfg" --out "$T/B" --threads 1 --quiet --until-cycle 4 || fail "run to cycle 4 exited $?"
ck=$(ls "$T"/B/restart/ckpt-*.h5 | tail -n 1)
"$BIN" resume "$ck" --out "$T/NEW" --threads 1 --quiet 2> "$T/err" || { cat "$T/err" >&2; fail "resume --out exited $?"; }
grep -q "series carried over" "$T/err" || { cat "$T/err" >&2; fail "no 'series carried over' message"; }
"$CMP" "$T/A/series.h5" "$T/NEW/series.h5" > "$T/cmp" 2>&1 || { cat "$T/cmp" >&2; fail "the moved run's series differs"; }
"$BIN" diff "$(ls "$T"/A/restart/ckpt-*.h5 | tail -n 1)" "$(ls "$T"/NEW/restart/ckpt-*.h5 | tail -n 1)" > "$T/diff" ||
  { cat "$T/diff" >&2; fail "the moved run's final state differs"; }
echo "resume --out: $(head -c 200 "$T/err" | head -n 1); $(cat "$T/cmp")"
mkdir -p "$T/C/restart" && cp "$ck" "$T/C/restart/"
"$BIN" resume "$T/C/restart/$(basename "$ck")" --out "$T/NEW2" --quiet 2> "$T/err"
rc=$?
[ $rc -eq 1 ] || { cat "$T/err" >&2; fail "resume --out without a series: exit $rc, expected 1"; }
grep -q "copy the run's series.h5 to" "$T/err" || { cat "$T/err" >&2; fail "no hint what to copy"; }
[ ! -e "$T/NEW2" ] || fail "NEW2 was created"
echo "without a series: exit 1, '$(grep -o "copy the run's series.h5 to [^,]*" "$T/err")', nothing created"
exit 0
