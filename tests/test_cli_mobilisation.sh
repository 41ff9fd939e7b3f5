#!/bin/sh
# test_cli_mobilisation.sh — `dilato mobilisation` (docs/analysis.md) on a small deposited
# packing: the tables and their columns; an elastic cycle (ΔT far below ΔT_c) is reversible
# (net displacement / excursion below 2e-3) while a large amplitude is not (above 1e-2);
# --skip advances unmeasured cycles; refusals name the field or the stage: too few cycles
# left, a scene that starts by depositing, bad options, an output folder that is a file.
# Usage: test_cli_mobilisation.sh PATH/TO/dilato
set -u
. "$(dirname "$0")/lib.sh"
BIN=${1:?usage: test_cli_mobilisation.sh DILATO}
case "$BIN" in /*) ;; *) BIN=$(pwd)/$BIN ;; esac
dl_tmpdir; W=$dl_tmp
cd "$W" || fail "cannot enter $W"
cat > deposit.cfg <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
grains = { count = 160; seed = 11; };
container = { width = 8.0; };
deposition = { drag = 3.0; settle_ke = 1e-7; relax_steps = 300000; batch = 40; };
cycling = { amplitude = 0.0; steps_per_cycle = 400; cycles = 0; };
output = { checkpoint_every = 0; checkpoint_minutes = 0; report_seconds = 100; };
CFG
"$BIN" run deposit.cfg --out D --quiet > /dev/null 2>&1 || fail "deposition run"
branch() { # NAME AMPLITUDE CYCLES
  cat > "$1.cfg" <<CFG
effects = ["gravity", "normal_damping", "friction", "wall_friction", "dilation"];
grains = { from = "D"; };
container = { width = 8.0; };
cycling = { amplitude = $2; steps_per_cycle = 5000; cycles = $3; };
CFG
}
# ΔT_c = 1.87e-4 for this law: 0.05 and 27 ΔT_c, measured after 10 cycles (the packing's
# own slow settling then moves it by less than 1e-3 of a small amplitude's excursion)
branch small 1e-5 14
branch large 5e-3 14
"$BIN" mobilisation small.cfg --skip 10 --cycles 2 --samples 8 --slice 2 --out small > small.txt 2> e.txt ||
  fail "mobilisation small: $(cat e.txt)"
"$BIN" mobilisation large.cfg --skip 10 --cycles 2 --samples 8 --slice 2 --out large > large.txt 2> e.txt ||
  fail "mobilisation large: $(cat e.txt)"
for d in small large; do
  for t in samples profile; do
    [ -s "$d/mobilisation_$t.tsv" ] || fail "$d/mobilisation_$t.tsv missing"
    [ ! -e "$d/mobilisation_$t.tsv.tmp" ] || fail "$d: a .tmp left behind"
  done
  head -2 "$d/mobilisation_profile.tsv" | tail -1 | grep -q "^h_lo_d	h_hi_d	depth_mid_d	contacts_mean	mobilised_fraction	" ||
    fail "$d: profile header: $(head -2 "$d/mobilisation_profile.tsv")"
  # 8 samples per cycle, 2 cycles: phases 0.125 ... 1 of each, in the samples table
  n=$(awk -F'\t' 'NR > 2 { print $1 " " $2 }' "$d/mobilisation_samples.tsv" | sort -u | wc -l)
  [ "$n" = 16 ] || fail "$d: $n distinct (cycle, phase) samples, expected 16"
  # the contacts of the profile add up to the packing's (160 grains: some hundreds)
  c=$(awk -F'\t' 'NR > 2 { s += $4 } END { printf "%d", s }' "$d/mobilisation_profile.tsv")
  [ "$c" -gt 100 ] && [ "$c" -lt 400 ] || fail "$d: $c grain-grain contacts in the profile"
done
grep -q "over 2 cycle(s) from cycle 10;" small.txt || fail "--skip 10: not measured from cycle 10: $(head -1 small.txt)"
# one line per measured cycle, with the distance from the first measured cycle's start
[ "$(grep -c "^    cycle 1[12]: .*; mean distance from the first measured cycle's start: " large.txt)" = 2 ] ||
  fail "per-cycle lines: $(cat large.txt)"
irr() { sed -n 's/.*largest excursion within it = \([0-9.e+-]*\).*/\1/p' "$1"; }
is=$(irr small.txt); il=$(irr large.txt)
echo "irreversibility: dT = 1e-5: $is; dT = 5e-3: $il"
awk -v a="$is" 'BEGIN { exit !(a + 0 < 2e-3) }' || fail "a cycle far below dT_c is irreversible: $is"
awk -v a="$il" 'BEGIN { exit !(a + 0 > 1e-2) }' || fail "a cycle far above dT_c is reversible: $il"

# refusals
"$BIN" mobilisation small.cfg --cycles 15 --out x > /dev/null 2> e.txt; [ $? -eq 1 ] || fail "too few cycles: exit 1"
grep -q "small.cfg: cycling.cycles: 14 leaves 14 cycle(s)" e.txt || fail "too few cycles: $(cat e.txt)"
"$BIN" mobilisation small.cfg --skip 13 --cycles 2 --out x > /dev/null 2> e.txt; [ $? -eq 1 ] || fail "skip + cycles: exit 1"
grep -q -- "--skip 13 --cycles 2 needs at least 15" e.txt || fail "skip + cycles: $(cat e.txt)"
"$BIN" mobilisation deposit.cfg --out x > /dev/null 2> e.txt; [ $? -eq 1 ] || fail "deposition scene: exit 1"
grep -q "starts in stage 'deposit', not 'cycle'" e.txt || fail "deposition scene: $(cat e.txt)"
"$BIN" mobilisation small.cfg --samples 0 > /dev/null 2> e.txt; [ $? -eq 2 ] || fail "--samples 0: exit 2"
grep -q -- "--samples: '0' is not an integer" e.txt || fail "--samples 0: $(cat e.txt)"
"$BIN" mobilisation small.cfg --threshold 2 > /dev/null 2> e.txt; [ $? -eq 2 ] || fail "--threshold 2: exit 2"
"$BIN" mobilisation > /dev/null 2> e.txt; [ $? -eq 2 ] || fail "no scene: exit 2"
[ ! -e x ] || fail "a refused run created its output folder"
: > afile
"$BIN" mobilisation small.cfg --out afile > /dev/null 2> e.txt; [ $? -eq 1 ] || fail "out is a file: exit 1"
grep -q "afile" e.txt || fail "out is a file: $(cat e.txt)"
# a second measurement into the same folder replaces the tables whole
cp small/mobilisation_profile.tsv before.tsv
"$BIN" mobilisation small.cfg --cycles 1 --samples 4 --slice 2 --out small > /dev/null 2>&1 || fail "rerun"
cmp -s before.tsv small/mobilisation_profile.tsv && fail "rerun did not replace the profile"
grep -q "means over 4 samples" small/mobilisation_profile.tsv || fail "rerun: $(head -1 small/mobilisation_profile.tsv)"
echo "test_cli_mobilisation.sh: ok"
