#!/bin/sh
# run.sh — rebuild Figs. 1–5 of Percier, Divoux & Taberlet.
#   usage: study/paper-scale/figures/run.sh [--quick] [BUILD_DIR] [OUT_DIR]
#          (defaults: build, out/figures or out/figures-quick)
#          study/paper-scale/figures/run.sh --campaign CAMPAIGN_DIR [BUILD_DIR] [OUT_DIR]
#          (default OUT_DIR: out/figures-campaign)
# Reduced scale (the first form):
# 1. deposits one packing per contact law (`dilato run` of a scene with rain-in, settling,
#    5000 relaxation steps and no cycles),
# 2. branches every scene from its law's packing (grains.from: the grains, their
#    velocities, spins, forces and tangential springs, nothing moved), one after the other
#    with `dilato run --threads $THREADS`,
# 3. runs the analysis tools on the series and draws OUT/png/fig1.png … fig5.png
#    with gnuplot from their TSV tables (OUT/analysis/).
# Scale (docs/figures.md): full N = 500, L = 10, 8000 steps/cycle, 80–150 cycles;
# --quick N = 300, L = 8, 2500 steps/cycle, 40 cycles. The paper: N = 7500, L = 30,
# 75000 steps/cycle, 1000 cycles.
# --campaign: the paper's scale. Steps 1 and 2 are the runs of a campaign folder
# (study/paper-scale/campaign.sh): the finished points of its `default` sweep (and
# of its family sweeps, for Fig. 1c) are analysed and drawn the same way; each figure takes
# the amplitude the paper shows when that run has finished, else the nearest finished one,
# and says which in its title (docs/paper-scale.md). The finished points of its `widths`
# sweep join Fig. 2(d) as the other widths (profiles in OUT/analysis/widths/).
# COMPACTION_TABLES="DIR/compaction_RUN.tsv ..." (--campaign): runs analysed before (their
# series elsewhere, their parameters in the compaction_summary.tsv beside each table) join
# Fig. 1 as if they were finished points; FIGS="1" then draws Fig. 1 alone and runs only
# dilato-compaction (the other figures need the series).
# Rerunning reuses the packing and every finished run (dilato run resumes, nothing left
# to do) and redraws the figures. THREADS (default 1) sets the force-pass threads: on a
# loaded shared machine 2 OpenMP threads ran 14x slower than 1 (docs/figures.md).
set -e
quick=0; campaign=""
if [ "$1" = "--quick" ]; then quick=1; shift; fi
if [ "$1" = "--campaign" ]; then
  campaign=${2:?usage: run.sh --campaign CAMPAIGN_DIR [BUILD_DIR] [OUT_DIR]}; shift 2
  [ -d "$campaign/runs/default" ] || { echo "figures: $campaign/runs/default not found: not a campaign folder (study/paper-scale/campaign.sh)" >&2; exit 1; }
fi
build=${1:-build}
if [ -n "$campaign" ]; then out=${2:-out/figures-campaign}
elif [ $quick = 1 ]; then out=${2:-out/figures-quick}; else out=${2:-out/figures}; fi
threads=${THREADS:-1}
bin="$build/dilato"
for b in "$bin" "$build/dilato-compaction"; do
  [ -x "$b" ] || { echo "figures: $b not found: build first (see README)" >&2; exit 1; }
done
command -v gnuplot >/dev/null || { echo "figures: gnuplot not found" >&2; exit 1; }
mkdir -p "$out/scenes" "$out/runs" "$out/series" "$out/analysis" "$out/png"
out=$(cd "$out" && pwd)
t_start=$(date +%s)
log() { echo "figures: [$(( $(date +%s) - t_start )) s] $*"; }

# ---- scale --------------------------------------------------------------------------
# nearest finished run to an amplitude: NAME of the run in $RUNS whose amplitude is closest
# in log to $1 among the runs of the default sweep (names dT...)
nearest() { printf '%s\n%s\n' "$RUNS" "${2:-}" | awk -v a="$1" '$1 ~ /^dT/ { d = log($2 / a); if (d < 0) d = -d
                                            if (best == "" || d < bd) { bd = d; best = $1 } } END { print best }'; }
# a campaign point that has finished; the container width of a scene file (33.0 -> 33)
finished() { [ "$(cut -d' ' -f1 "$1/exit" 2>/dev/null)" = 0 ]; }
width_of() { grep -v '^[[:space:]]*#' "$1" | sed -n 's/.*width = \([0-9.]*\);.*/\1/p' | head -1 | sed 's/\.0*$//'; }
if [ -n "$campaign" ]; then
  # the finished points of the campaign: name amplitude kt cycles (series linked below)
  skip=20; short=1:10; long=""
  # the default sweep and every family sweep the campaign has (`family-*`), so that a new
  # family joins Fig. 1c without a change here
  RUNS=$(for sw in default $(cd "$campaign/runs" && for d in family-*; do [ -d "$d" ] && echo "$d"; done); do
    [ -f "$campaign/runs/$sw/index.tsv" ] || continue
    for p in "$campaign/runs/$sw/points"/p*; do
      finished "$p" || continue
      cfg=$(grep -v '^[[:space:]]*#' "$p/scene.cfg")
      amp=$(echo "$cfg" | sed -n 's/.*amplitude = \([^;]*\);.*/\1/p' | head -1)
      kt=$(echo "$cfg" | sed -n 's/.*kt = \([^;]*\);.*/\1/p' | head -1)
      kn=$(echo "$cfg" | sed -n 's/.*kn = \([^;]*\);.*/\1/p' | head -1)
      cyc=$(echo "$cfg" | sed -n 's/.*cycles = \([0-9]*\);.*/\1/p' | head -1)
      S=$(echo "$cfg" | sed -n 's/.*steps_per_cycle = \([0-9]*\);.*/\1/p' | head -1)
      # 0.00056 -> 5.6e-4, 33000.0 -> 3.3e4 (the names of the reduced-scale runs)
      amp=$(awk -v v="$amp" 'BEGIN { e = sprintf("%.4e", v); split(e, m, "e"); sub(/0+$/, "", m[1]); sub(/\.$/, "", m[1])
                                     printf "%se%d", m[1], m[2] + 0 }')
      awk -v v="$kn" 'BEGIN { exit !(v < 5e4) }' && kt="kn1e4" || kt=$(awk -v v="$kt" 'BEGIN { e = sprintf("%.4e", v); split(e, m, "e")
                                     sub(/0+$/, "", m[1]); sub(/\.$/, "", m[1]); printf "%se%d", m[1], m[2] + 0 }')
      case $sw in default) n="dT$amp";; *) n="${sw#family-}-dT$amp";; esac
      echo "$n $amp $kt $cyc $p $S"
    done
  done | awk '{ k = ++seen[$1]; if (k > 1 || dup[$1]) $1 = $1 "-" substr($5, length($5) - 3) } 1')
  # the tables of COMPACTION_TABLES: name amplitude (from the summary beside each)
  TRUNS=$(for t in ${COMPACTION_TABLES:-}; do
    [ -f "$t" ] && [ -f "$(dirname "$t")/compaction_summary.tsv" ] || { echo "figures: $t: no such table, or no compaction_summary.tsv beside it" >&2; exit 1; }
    n=$(basename "$t" .tsv); n=${n#compaction_}
    awk -F'\t' -v r="$n" 'NR > 1 && $1 == r { print r, $2; f = 1 } END { exit !f }' "$(dirname "$t")/compaction_summary.tsv" ||
      { echo "figures: $t: run $n has no row in its compaction_summary.tsv" >&2; exit 1; }
  done) || exit 1
  dup=$(printf '%s\n%s\n' "$RUNS" "$TRUNS" | awk 'NF { print $1 }' | sort | uniq -d | head -1)
  [ -z "$dup" ] || { echo "figures: run $dup is both a finished campaign point and in COMPACTION_TABLES" >&2; exit 1; }
  [ -n "$RUNS" ] || [ -n "$TRUNS" ] || { echo "figures: no finished point in $campaign/runs/default yet (campaign.sh status $campaign)" >&2; exit 1; }
  S=$(echo "$RUNS" | awk 'NR == 1 { print $6 }')
  # N and L of the title: the first run's width and its deposition's grain count
  p1=$(echo "$RUNS" | awk 'NR == 1 { print $5 }')
  L=$(width_of "$p1/scene.cfg")
  src=$(sed -n 's/^[[:space:]]*from[[:space:]]*=[[:space:]]*"\([^"]*\)".*/\1/p' "$p1/scene.cfg" | head -1)
  N=$(grep -v '^[[:space:]]*#' "$src/scene.cfg" 2>/dev/null | sed -n 's/.*count = \([0-9]*\);.*/\1/p' | head -1)
  [ -n "$N" ] || N="?"
  NCMP=$(echo "$RUNS" | awk '$1 ~ /^dT/ { if (m == "" || $4 < m) m = $4 } END { print (m == "" ? 1000 : m) }')
  FIG1A=$(nearest 1e-5 "$TRUNS"); FIG1B=$(nearest 2.5e-3 "$TRUNS"); FIG3=$(nearest 5e-3)
  FIG2=$(echo "$RUNS" | awk '$1 ~ /^dT/ && $2 > 1.87e-4 { printf "%s ", $1 }' | sed 's/ $//')
  [ -n "$FIG2" ] || FIG2=$FIG1B
  FIG4=$FIG2
  FIG5=$(for a in 5.6e-4 1.87e-4 1.87e-5; do nearest $a; done | awk '!seen[$0]++' | tr '\n' ' ' | sed 's/ $//')
  # the finished points of the `widths` sweep (other column widths, Fig. 2d): name L<width>, folder
  WRUNS=$(for p in "$campaign/runs/widths/points"/p*; do
    finished "$p" || continue
    echo "L$(width_of "$p/scene.cfg") $p"
  done)
elif [ $quick = 1 ]; then
  N=300; L=8; S=2500; batch=64; skip=5; short=1:4; long=6:14
  # name amplitude kt cycles
  RUNS="dT1.87e-5 1.87e-5 3.3e4 40
dT1.87e-4 1.87e-4 3.3e4 40
dT5.6e-4 5.6e-4 3.3e4 40
dT2.5e-3 2.5e-3 3.3e4 40
dT5e-3 5e-3 3.3e4 40"
  FIG1A=dT1.87e-5; NCMP=40
  FIG2=""; for r in dT5.6e-4 dT2.5e-3; do FIG2="$FIG2 $r"; done
  FIG4="dT5.6e-4 dT2.5e-3 dT5e-3"
else
  N=500; L=10; S=8000; batch=80; skip=20; short=1:10; long=""
  RUNS="dT1e-5 1e-5 3.3e4 80
dT1.87e-5 1.87e-5 3.3e4 80
dT6e-5 6e-5 3.3e4 80
dT1.87e-4 1.87e-4 3.3e4 80
dT2.5e-4 2.5e-4 3.3e4 150
dT5.6e-4 5.6e-4 3.3e4 150
dT1e-3 1e-3 3.3e4 150
dT2.5e-3 2.5e-3 3.3e4 150
dT5e-3 5e-3 3.3e4 150
kt3300-dT6e-5 6e-5 3300 80
kt3300-dT6e-4 6e-4 3300 80
kt3300-dT2.5e-3 2.5e-3 3300 80"
  FIG1A=dT1e-5; NCMP=80
  FIG2="dT2.5e-4 dT5.6e-4 dT1e-3 dT2.5e-3"
  FIG4="dT2.5e-4 dT5.6e-4 dT1e-3 dT2.5e-3 dT5e-3"
fi
[ -n "$campaign" ] || { FIG1B=dT2.5e-3; FIG3=dT5e-3; FIG5="dT5.6e-4 dT1.87e-4 dT1.87e-5"; }   # 3, 1, 0.1 dT_c

# ---- 1. one deposited packing per contact law -----------------------------------------
# every scene branches from the packing deposited with its own k_t (a branch that changed
# the law would start from springs loaded under another one and relax at its first cycles)
deposit() { # NAME KT
  cat > "$out/scenes/deposit-$1.cfg" <<EOF
# generated by study/paper-scale/figures/run.sh: the packing the k_t = $2 scenes branch from
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
gravity = 9.81;
grains = { count = $N; polydispersity = 0.2; seed = 1; };
container = { width = $L; };
contact = { kn = 1e5; eta = 100.0; kt = $2; mu = 0.3; };
deposition = { drag = 3.0; batch = $batch; settle_ke = 1e-6; max_steps = 5000000; relax_steps = 5000; };
cycling = { amplitude = 0.0; steps_per_cycle = $S; cycles = 0; };
output = { checkpoint_every = 0; checkpoint_minutes = 10.0; report_seconds = 60.0; };
EOF
  log "depositing $N grains in a column $L wide (k_t = $2)"
  "$bin" run "$out/scenes/deposit-$1.cfg" --out "$out/deposit-$1" --threads "$threads" --quiet
}
if [ -n "$campaign" ]; then
  echo "$RUNS" | while read -r name amp kt cycles p rest; do ln -sf "$p/series.h5" "$out/series/$name.h5"; done
  log "campaign $campaign: $(echo "$RUNS" | wc -l) finished runs: $(echo "$RUNS" | awk '{ printf "%s ", $1 }')"
  if [ -n "$WRUNS" ]; then
    mkdir -p "$out/series-widths"
    echo "$WRUNS" | while read -r name p; do ln -sf "$p/series.h5" "$out/series-widths/$name.h5"; done
    log "campaign $campaign: finished width runs: $(echo "$WRUNS" | awk '{ printf "%s ", $1 }')"
  fi
else
for kt in $(echo "$RUNS" | awk '{ print $3 }' | sort -u); do deposit "kt$kt" "$kt"; done

# ---- 2. the scenes, one after the other -----------------------------------------------
echo "$RUNS" | while read -r name amp kt cycles; do
  cfg="$out/scenes/$name.cfg"
  cat > "$cfg" <<EOF
# generated by study/paper-scale/figures/run.sh ($( [ $quick = 1 ] && echo quick || echo full ) scale)
effects = ["gravity", "normal_damping", "friction", "wall_friction", "dilation"];
gravity = 9.81;
grains = { from = "../deposit-kt$kt"; };     # the final checkpoint of its law's deposition
container = { width = $L; };
contact = { kn = 1e5; eta = 100.0; kt = $kt; mu = 0.3; };
cycling = { amplitude = $amp; steps_per_cycle = $S; cycles = $cycles; };
output = { snapshot_every = 1; checkpoint_every = 0; checkpoint_minutes = 10.0; report_seconds = 60.0; };
EOF
  t0=$(date +%s)
  "$bin" run "$cfg" --out "$out/runs/$name" --threads "$threads" --quiet
  ln -sf "../runs/$name/series.h5" "$out/series/$name.h5"
  log "run $name (dT = $amp, kt = $kt, $cycles cycles): $(( $(date +%s) - t0 )) s"
done
fi

# ---- 3. analysis ------------------------------------------------------------------------
a="$out/analysis"; s="$out/series"
sl() { for r in "$@"; do printf '%s ' "$s/$r.h5"; done; }
all=$(echo "$RUNS" | while read -r name rest; do if [ -n "$name" ]; then printf '%s ' "$s/$name.h5"; fi; done)
lw=""; [ -n "$long" ] && lw="--long $long"
# Fig. 1: all runs, dphi after the same number of cycles
"$build/dilato-compaction" --out "$a" --cycles "$NCMP" $all ${COMPACTION_TABLES:-} > "$a/compaction.out"
if [ "${FIGS:-}" != 1 ]; then
# Fig. 2: profiles of every run (h_c per run), the figure shows four
"$build/dilato-profile" --out "$a" --skip "$skip" $all > "$a/profile.out"
# Fig. 2(d): the campaign's width runs, unless WIDTHS_SUMMARY names other ones
if [ -n "${WRUNS:-}" ] && [ -z "${WIDTHS_SUMMARY:-}" ]; then
  mkdir -p "$a/widths"
  "$build/dilato-profile" --out "$a/widths" --skip "$skip" \
    $(echo "$WRUNS" | while read -r name p; do printf '%s ' "$out/series-widths/$name.h5"; done) > "$a/widths/profile.out"
  WIDTHS_SUMMARY="$a/widths/profile_summary.tsv"; WIDTHS_LABEL="the campaign widths sweep"
  export WIDTHS_SUMMARY WIDTHS_LABEL
fi
# Figs. 3, 4: MSD and its fits
"$build/dilato-msd" --out "$a" --skip "$skip" --short "$short" $lw $(sl $FIG4 $FIG3 | tr ' ' '\n' | sort -u) > "$a/msd.out"
"$build/dilato-pdf" --out "$a" --skip "$skip" $(sl $FIG3) > "$a/pdf.out"
H3=$(awk -F'\t' -v r="$FIG3" '$1 == r { print $5 }' "$a/profile_summary.tsv")
"$build/dilato-trajectory" --out "$a" --skip "$skip" --height "$(awk -v h="$H3" 'BEGIN { print h / 2 }')" $(sl $FIG3) > "$a/trajectory.out"
# Fig. 5: hot spots, and the whole packing at the first window (background)
"$build/dilato-hotspots" --out "$a" --skip "$skip" $(sl $FIG5) > "$a/hotspots.out"
mkdir -p "$a/all"
for r in $FIG5; do
  Hr=$(awk -F'\t' -v r="$r" '$1 == r { print $5 }' "$a/profile_summary.tsv")
  "$build/dilato-trajectory" --out "$a/all" --no-plot --skip "$skip" \
    --height "$(awk -v h="$Hr" 'BEGIN { print h / 2 }')" --band "$(awk -v h="$Hr" 'BEGIN { print 2 * h + 4 }')" \
    "$s/$r.h5" > /dev/null
  awk -F'\t' -v f="$skip" 'NR == 1 || $2 == f' "$a/all/trajectory_$r.tsv" > "$a/all/frame_$r.tsv"
  rm -f "$a/all/trajectory_$r.tsv"
done
fi
log "analysis done"

# ---- 4. figures -------------------------------------------------------------------------
here=$(cd "$(dirname "$0")" && pwd)
# Fig. 1(a): every run of FIG1B's family at or below ΔT_c, lowest first (the paper's 1e-5
# alone is flat to 1e-9 at the paper's scale: it shows no regime)
F1=$(awk -F'\t' -v b="$FIG1B" 'NR == 1 { next } { fam[$1] = $17; x[$1] = $7; r[NR] = $1 }
       END { for (i in r) if (fam[r[i]] == fam[b] && x[r[i]] <= 1.05) print x[r[i]], r[i] }' "$a/compaction_summary.tsv" |
     sort -g | awk '{ printf "%s ", $2 }' | sed 's/ $//')
[ -n "$F1" ] && FIG1A=$F1
SKIP=$skip; export SKIP
sh "$here/plot.sh" "$out" "$N" "$L" "$S" "$FIG1A" "$FIG1B" "$FIG2" "$FIG3" "$FIG4" "$FIG5"
log "figures in $out/png:"
ls -l "$out"/png/*.png
