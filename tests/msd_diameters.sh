#!/bin/sh
# msd_diameters.sh DILATO DILATO_MSD WORK — dilato-msd --diameters A:B (a size class) on the
# series of a 120-grain column (5 cycles at 13 Delta T_c, written here): two
# classes that split the diameter law hold every grain once (their per-slice grain counts add
# up to the unfiltered ones, rattlers kept and every slice fitted, so that nothing else is
# set apart); an empty class and a reversed range are refused with their messages.
. "$(dirname "$0")/lib.sh"
dilato=$1 msd=$2 work=$3
dl_workdir "$work"
cat > col.cfg <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
gravity = 9.81;
grains = { count = 120; seed = 4; };
container = { width = 8.0; };
deposition = { batch = 40; settle_ke = 1e-4; relax_steps = 500; max_steps = 400000; };
cycling = { amplitude = 2.5e-3; steps_per_cycle = 1000; cycles = 5; };
output = { snapshot_every = 1; checkpoint_every = 5; };
CFG
"$dilato" run col.cfg --out run --quiet || fail "dilato run"
series=run/series.h5
run() { "$msd" --no-plot --keep-rattlers --min-grains 1 --skip 0 --slice 2 --short 1:2 --out "$1" "$series" ${2:+--diameters "$2"} > "$1.log" 2>&1; }
run all || { cat all.log; fail "unfiltered run"; }
run small 0:1 || { cat small.log; fail "class [0, 1)"; }
run large 1:100 || { cat large.log; fail "class [1, 100)"; }
n=$(sed -n 's/.*: \([0-9]*\) grains, .*/\1/p' all.log | head -1)
ns=$(sed -n 's/.*: \([0-9]*\) of [0-9]* grains have a rest diameter.*/\1/p' small.log)
nl=$(sed -n 's/.*: \([0-9]*\) of [0-9]* grains have a rest diameter.*/\1/p' large.log)
[ -n "$ns" ] && [ -n "$nl" ] && [ "$ns" -gt 0 ] && [ "$nl" -gt 0 ] || fail "class sizes '$ns' '$nl' (want both > 0)"
[ $((ns + nl)) -eq "$n" ] || fail "classes hold $ns + $nl grains, the series $n"
# per slice: ngrains(small) + ngrains(large) = ngrains(all)
col() { awk -F'\t' 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next } { print $(c["slice"]) "\t" $(c["ngrains"]) }' "$1/msd_fits.tsv"; }
col all > a.txt; col small > s.txt; col large > l.txt
awk -F'\t' 'FILENAME == ARGV[1] { a[$1] = $2; next } FILENAME == ARGV[2] { s[$1] = $2; next } { l[$1] = $2 }
            END { for (k in a) if (s[k] + l[k] != a[k]) { print "slice " k ": " s[k] " + " l[k] " != " a[k]; bad = 1 } exit bad }' \
  a.txt s.txt l.txt || fail "per-slice grain counts do not add up"
"$msd" --no-plot --out e1 --skip 0 --diameters 5:6 "$series" > e1.log 2>&1 && fail "an empty class accepted"
grep -q 'no grain of that size' e1.log || { cat e1.log; fail "empty class: message"; }
"$msd" --no-plot --out e2 --diameters 1:0.5 "$series" > e2.log 2>&1
[ $? -eq 2 ] || fail "a reversed range is not a usage error"
grep -q "bad value '1:0.5' for --diameters" e2.log || { cat e2.log; fail "reversed range: message"; }
echo "msd_diameters.sh: ok ($ns + $nl = $n grains)"
