#!/usr/bin/env bash
# Reference peer for dilato's speed benchmark: LAMMPS on the paper scene.
#
#   bench/lammps/run_lammps.sh [--ranks 1|2] [--steps S] [--reps K]
#                              [--skin D] [--redeposit] [--deposit-only]
#
# stdout (machine-readable, one line per repetition, then the summary):
#   lammps rep=1 ranks=1 steps=20000 N=7500 loop_s=... psps=... z_pair=... z_wall=... neigh_builds=... cpu_pct=...
#   lammps ranks=1 steps=20000 N=7500 reps=3 median_loop_s=... median_psps=... z_pair=... z_wall=...
# psps = particle-steps per second = N*steps/loop_time (LAMMPS' own "Loop time").
# z_pair = mean grain-grain contacts per grain (compute contact/atom) at the last
# step, z_wall = wall contacts per grain; cpu_pct = LAMMPS' "% CPU use" (well
# below 100 means the cores were shared and the timing is pessimistic).
# Progress and errors go to stderr; logs to bench/lammps/out/.
# The settled packing is made once by deposit.in (1 rank, deterministic) and
# cached in bench/lammps/cache/ (re-made when deposit.in or scene.in change).
# Env: LMP=/path/to/lmp to pick the binary, MPIRUN=... for the launcher.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ranks=1 steps=20000 reps=3 skin=0.1 redeposit=0 deponly=0

die() { echo "run_lammps.sh: $*" >&2; exit 2; }
usage() { sed -n '2,16p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }

while [[ $# -gt 0 ]]; do
  case "$1" in
    --ranks)  ranks=${2:?--ranks needs a value}; shift 2 ;;
    --steps)  steps=${2:?--steps needs a value}; shift 2 ;;
    --reps)   reps=${2:?--reps needs a value}; shift 2 ;;
    --skin)   skin=${2:?--skin needs a value}; shift 2 ;;
    --ranks=*) ranks=${1#*=}; shift ;;
    --steps=*) steps=${1#*=}; shift ;;
    --reps=*)  reps=${1#*=}; shift ;;
    --skin=*)  skin=${1#*=}; shift ;;
    --redeposit) redeposit=1; shift ;;
    --deposit-only) deponly=1; shift ;;
    -h|--help) usage; exit 0 ;;
    *) usage >&2; die "unknown argument '$1'" ;;
  esac
done
[[ $ranks =~ ^[1-9][0-9]*$ ]] || die "--ranks must be a positive integer (got '$ranks')"
[[ $steps =~ ^[1-9][0-9]*$ ]] || die "--steps must be a positive integer (got '$steps')"
[[ $reps  =~ ^[1-9][0-9]*$ ]] || die "--reps must be a positive integer (got '$reps')"
(( ranks <= 2 )) || echo "run_lammps.sh: warning: $ranks ranks on a $(nproc)-core machine" >&2

# --- find LAMMPS -----------------------------------------------------------
lmp=${LMP:-}
if [[ -z $lmp ]]; then
  for c in lmp lmp_serial lmp_mpi lammps; do
    if command -v "$c" >/dev/null 2>&1; then lmp=$(command -v "$c"); break; fi
  done
fi
[[ -n $lmp && -x $lmp ]] || die "LAMMPS not found (no lmp/lmp_serial/lmp_mpi in PATH; set LMP=...). Install it: apt-get install lammps"
lmp_help=$("$lmp" -h 2>/dev/null || true)
grep -qw 'granular' <<<"$lmp_help" \
  || die "$lmp lacks pair_style granular (GRANULAR package); apt-get install lammps"

launch=("$lmp")
if (( ranks > 1 )); then
  mpirun=${MPIRUN:-$(command -v mpirun || true)}
  [[ -n $mpirun ]] || die "mpirun not found (needed for --ranks $ranks): apt-get install openmpi-bin"
  launch=("$mpirun" -np "$ranks")
  if "$mpirun" --version 2>&1 | grep -q 'Open MPI'; then
    launch=("$mpirun" --allow-run-as-root --bind-to none -np "$ranks")
  fi
  launch+=("$lmp")
fi
export OMP_NUM_THREADS=1

mkdir -p "$here/cache" "$here/out"
cd "$here"   # the decks include scene.in by relative path

# --- settled packing (cached) ----------------------------------------------
key=$(cat deposit.in scene.in | sha256sum | cut -c1-16)
restart="$here/cache/settled.restart"
(
  flock 9
  if (( redeposit )) || [[ ! -s $restart ]] || [[ "$(cat cache/settled.key 2>/dev/null)" != "$key" ]]; then
    echo "run_lammps.sh: depositing 7500 grains (one rank; a few minutes) ..." >&2
    rm -f "$restart" cache/settled.key
    if ! "$lmp" -in deposit.in -var cache "$here/cache" -log out/deposit.log -screen none; then
      grep -E 'ERROR' out/deposit.log >&2 || true
      die "deposition failed, see $here/out/deposit.log"
    fi
    grep -E '^(SETTLED|DEPOSIT)' out/deposit.log >&2 || true
    echo "$key" > cache/settled.key
  fi
) 9>"$here/cache/.lock"
(( deponly )) && exit 0

# --- timed cycling segment, K repetitions -------------------------------------
psps_all=() loop_all=()
N=7500 zp=NA zw=NA
for ((k = 1; k <= reps; k++)); do
  log="out/cycle.r${ranks}.s${steps}.$$.${k}.log"
  if ! "${launch[@]}" -in paper.in -var steps "$steps" -var cache "$here/cache" \
        -var skin "$skin" -log "$log" -screen none >/dev/null 2>"$log.err"; then
    grep -E 'ERROR' "$log" "$log.err" >&2 || true
    die "LAMMPS run failed (rep $k), see $here/$log"
  fi
  read -r loop nproc nst N < <(awk '/^Loop time of/ {t=$4; p=$6; s=$9; n=$12} END {print t, p, s, n}' "$log")
  [[ -n ${loop:-} && $nst == "$steps" ]] || die "no 'Loop time' line for $steps steps in $log"
  zp=$(sed -n 's/^CYCLE .*z_pair=\([^ ]*\).*/\1/p' "$log" | tail -1)
  zw=$(sed -n 's/^CYCLE .*z_wall=\([^ ]*\).*/\1/p' "$log" | tail -1)
  nb=$(awk -F'= ' '/^Neighbor list builds/ {b=$2} END {print b}' "$log")
  cpu=$(awk '/% CPU use with/ {c=$1} END {sub("%", "", c); print c}' "$log")
  psps=$(awk -v n="$N" -v s="$steps" -v t="$loop" 'BEGIN {printf "%.4g", n*s/t}')
  psps_all+=("$psps"); loop_all+=("$loop")
  echo "lammps rep=$k ranks=$nproc steps=$steps N=$N loop_s=$loop psps=$psps z_pair=$zp z_wall=$zw neigh_builds=$nb cpu_pct=$cpu"
  rm -f "$log.err"
done

median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {if (NR%2) print a[(NR+1)/2]; else printf "%.6g\n", (a[NR/2]+a[NR/2+1])/2}'; }
mp=$(median "${psps_all[@]}"); ml=$(median "${loop_all[@]}")
mp=$(awk -v x="$mp" 'BEGIN {printf "%.3g", x}')
echo "lammps ranks=$ranks steps=$steps N=$N reps=$reps median_loop_s=$ml median_psps=$mp z_pair=$zp z_wall=$zw"
