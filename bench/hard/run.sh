#!/bin/sh
# bench/hard/run.sh — the stability suite at full sizes, through the `dilato` program:
# each case rains its grains in with the engine's own deposition protocol, settles,
# relaxes and runs CYCLES thermal cycles; the table gives the exit status (0 ok, 3 the
# run stopped as unstable: its message is printed), the largest overlap/d and the kinetic
# energy of the last progress line, and the wall time. The quick sizes of the same cases
# are ctest's test_hard.* (tests/test_hard.c); docs/robustness.md has both sets of numbers.
#   sh bench/hard/run.sh [DILATO] [OUTDIR]      env: N (1000), CYCLES (2), CASES (all)
# The tall column is N = 2e4 in L = 25 whatever N says (about 11 min on 2 cores: CASES=tall).
set -u
B=${1:-build/dilato}
OUT=${2:-out/bench-hard}
N=${N:-1000}
CYCLES=${CYCLES:-2}
CASES=${CASES:-"stiff soft dt_near dT_large dT_small mu0 mu1 kt100 ktkn mono poly50 tall"}
mkdir -p "$OUT"
printf '%-9s %6s %5s %6s %12s %12s %8s\n' case N L status max_ovl/d KE wall_s
for c in $CASES; do
  n=$N; L=25; contact="kn = 1e5; kt = 3.3e4; mu = 0.3; eta = 100;"; poly=0.2; amp=1e-3; integ=""
  eff='"gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"'
  case $c in
    stiff) contact="kn = 1e7; kt = 3.3e6; mu = 0.3; eta = 1000;" ;;
    soft) contact="kn = 1e3; kt = 330; mu = 0.3; eta = 10;" ;;
    dt_near) integ="integration = { dt = 2e-3; };" ;;   # 0.5 x the limit 4e-3
    dT_large) amp=1e-2 ;;
    dT_small) amp=1e-5 ;;
    mu0) contact="kn = 1e5; kt = 3.3e4; mu = 0; eta = 100;"; eff='"gravity", "normal_damping", "drag", "dilation"' ;;
    mu1) contact="kn = 1e5; kt = 3.3e4; mu = 1; eta = 100;" ;;
    kt100) contact="kn = 1e5; kt = 100; mu = 0.3; eta = 100;" ;;
    ktkn) contact="kn = 1e5; kt = 1e5; mu = 0.3; eta = 100;" ;;
    mono) poly=0 ;;
    poly50) poly=0.5 ;;
    tall) n=20000 ;;
  esac
  cat > "$OUT/$c.cfg" <<CFG
effects = [$eff];
grains = { count = $n; polydispersity = $poly; };
container = { width = $L; };
contact = { $contact };
$integ
cycling = { amplitude = $amp; steps_per_cycle = 10000; cycles = $CYCLES; };
output = { checkpoint_every = 1; report_seconds = 5; };
CFG
  rm -rf "$OUT/$c"
  t0=$(date +%s)
  "$B" run "$OUT/$c.cfg" --out "$OUT/$c" > "$OUT/$c.log" 2>&1
  st=$?
  t1=$(date +%s)
  last=$(grep ' overlap/d ' "$OUT/$c.log" | tail -1)
  ovl=$(echo "$last" | sed -n 's/.*overlap\/d \([^ ]*\).*/\1/p')
  ke=$(echo "$last" | sed -n 's/.* KE \([^ ]*\).*/\1/p')
  printf '%-9s %6s %5s %6s %12s %12s %8s\n' "$c" "$n" "$L" "$st" "${ovl:-?}" "${ke:-?}" $((t1 - t0))
  [ $st -ne 0 ] && grep 'run stopped\|dilato:' "$OUT/$c.log" | tail -2
done
echo "machine: $(uname -m), $(nproc) cores; commit $(git rev-parse --short HEAD 2>/dev/null); N=$N, CYCLES=$CYCLES"
