# tests/lib.sh — what the shell tests share, sourced first by each of them: the script's
# name in its messages, failing and skipping, a fresh work folder or a temporary one, the
# clean-up at exit, the python3 a check needs, the sanitizer build's flag, and the tiny
# column scene. POSIX sh (the tests run under dash); every name it sets starts with dl_
# (public) or _dl_ (its own), but for fail and OMP_WAIT_POLICY (exported as passive: the
# tests share their cores, so idle OpenMP threads sleep instead of spinning).
#
# ctest runs every script as `sh SOURCE_DIR/tests/NAME.sh ARGS...` (tests/*.cmake), so $0
# is the script's source file and a script starts with
#     #!/bin/sh
#     # NAME.sh ARGS — what it checks
#     . "$(dirname "$0")/lib.sh"
# (a script of tests/crash/ sources "$(dirname "$0")/../lib.sh"). The paths ctest passes
# are absolute, so a script may enter its work folder and still use them.
#
#   dl_name            the script's name in every message (NAME.sh); a script may change it
#                      (examples_c.sh adds its step).
#   fail MSG...        prints "NAME: FAIL: MSG" on stderr, then "NAME: files kept in DIR" when
#                      a work folder is set (dl_work), and exits 1 (the exit runs dl_cleanup).
#   dl_skip MSG...     prints "NAME: skipped: MSG" and exits 77 (the test's registration says
#                      SKIP_RETURN_CODE 77).
#   dl_workdir DIR     empties DIR (rm -rf, mkdir -p) and enters it; dl_work is DIR as an
#                      absolute path. The folder stays after the test, for a look.
#   dl_tmpdir          makes a folder with mktemp -d under ${TMPDIR:-/tmp}, in dl_tmp (not
#                      entered) and dl_work. It is removed at exit when the script passes
#                      or skips (status 0 or 77), kept and named when it fails.
#   dl_work            the folder fail names; set by the two above, or by the script.
#   dl_cleanup         a command the script may set (run with eval, once, at exit: passed,
#                      failed or stopped by a signal, before dl_tmp is removed): kill a
#                      background process, unmount a file system. dl_status holds the exit
#                      status meanwhile. A script sets no EXIT trap of its own: this file
#                      holds it (and exits on HUP, INT and TERM, so that it runs).
#   dl_python [MOD...] prints the python3 that imports every module MOD: /usr/bin/python3
#                      first (Debian's, the one that sees python3-h5py; a python3 earlier on
#                      PATH may be another build), else python3 on PATH; status 1 if neither.
#   dl_sanitized       true in a sanitizer build (DILATO_SANITIZED, which the registration
#                      sets from DILATO_SANITIZE).
#   dl_tiny_scene FILE [LINE...]
#                      writes the tiny column to FILE: 60 grains rained into a container 6 d
#                      wide, then 3 cycles of 1000 steps at ΔT = 5e-3, a frame per cycle and a
#                      checkpoint at the end (a few seconds). Each LINE "KEY = ...;" replaces
#                      the line of that top-level KEY, or is added at the end when the scene
#                      has no such line; a comment LINE ("# ...") goes at the top.

OMP_WAIT_POLICY=passive
export OMP_WAIT_POLICY

dl_name=$(basename "$0")
dl_work=
dl_tmp=
dl_cleanup=
dl_status=
_dl_named=

_dl_exit() {
  dl_status=$?
  if [ -n "$dl_cleanup" ]; then
    _dl_c=$dl_cleanup
    dl_cleanup=
    eval "$_dl_c" || :
  fi
  [ -n "$dl_tmp" ] || return 0
  case $dl_status in
    0 | 77) rm -rf "$dl_tmp" ;;
    *) [ -n "$_dl_named" ] || echo "$dl_name: files kept in $dl_tmp" >&2 ;;
  esac
}
trap _dl_exit EXIT
trap 'exit 129' HUP
trap 'exit 130' INT
trap 'exit 143' TERM

fail() {
  echo "$dl_name: FAIL: $*" >&2
  if [ -n "$dl_work" ]; then
    echo "$dl_name: files kept in $dl_work" >&2
    _dl_named=1
  fi
  exit 1
}

dl_skip() {
  echo "$dl_name: skipped: $*"
  exit 77
}

dl_workdir() {
  [ -n "$1" ] || fail "dl_workdir: no folder given"
  rm -rf "$1" && mkdir -p "$1" && cd "$1" || fail "cannot make the work folder $1"
  dl_work=$(pwd)
}

dl_tmpdir() {
  dl_tmp=$(mktemp -d "${TMPDIR:-/tmp}/dilato-$(basename "$0" .sh).XXXXXX") ||
    fail "mktemp -d in ${TMPDIR:-/tmp} failed"
  dl_work=$dl_tmp
}

dl_python() {
  for _dl_py in /usr/bin/python3 "$(command -v python3)"; do
    [ -n "$_dl_py" ] && [ -x "$_dl_py" ] || continue
    _dl_all=1
    for _dl_m in "$@"; do
      "$_dl_py" -c "import $_dl_m" 2> /dev/null || { _dl_all=; break; }
    done
    [ -n "$_dl_all" ] && { echo "$_dl_py"; return 0; }
  done
  return 1
}

dl_sanitized() {
  case "${DILATO_SANITIZED:-}" in ON | 1 | TRUE | YES | on | true | yes) return 0 ;; esac
  return 1
}

dl_tiny_scene() {
  _dl_f=${1:?dl_tiny_scene FILE [LINE...]}
  shift
  cat > "$_dl_f" <<'CFG' || fail "cannot write $_dl_f"
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
gravity = 9.81;
grains = { count = 60; seed = 5; };
container = { width = 6.0; };
deposition = { batch = 30; settle_ke = 1e-3; relax_steps = 500; max_steps = 200000; };
cycling = { amplitude = 5e-3; steps_per_cycle = 1000; cycles = 3; };
output = { snapshot_every = 1; checkpoint_every = 3; };
CFG
  _dl_top=
  for _dl_l in "$@"; do
    case $_dl_l in
      '#'*) _dl_top=$_dl_top$_dl_l'
' ;;
      *) _dl_k=${_dl_l%%=*}
        _dl_k=${_dl_k%"${_dl_k##*[! ]}"}
        _dl_k=$_dl_k _dl_l=$_dl_l awk 'BEGIN { k = ENVIRON["_dl_k"] " = "; l = ENVIRON["_dl_l"] }
          !done && index($0, k) == 1 { print l; done = 1; next } { print }
          END { if (!done) print l }' "$_dl_f" > "$_dl_f.tmp" && mv "$_dl_f.tmp" "$_dl_f" ||
          fail "cannot write $_dl_f" ;;
    esac
  done
  if [ -n "$_dl_top" ]; then
    { printf '%s' "$_dl_top"; cat "$_dl_f"; } > "$_dl_f.tmp" && mv "$_dl_f.tmp" "$_dl_f" ||
      fail "cannot write $_dl_f"
  fi
}
