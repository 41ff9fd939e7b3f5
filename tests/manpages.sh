#!/bin/sh
# manpages.sh MAN_DIR — the man pages made by help2man at build time keep the help texts'
# non-ASCII characters: dilato-check.1 says ΔT_c (0.2.0's pages had "??" for each of
# them), no page holds "??", and `man -l` in a UTF-8 locale shows ΔT_c. Skipped (77)
# without pages (no help2man at build time).
. "$(dirname "$0")/lib.sh"
dir=$1
[ -f "$dir/dilato-check.1" ] || dl_skip "no man pages in $dir (help2man missing at build time)"
grep -q 'ΔT_c' "$dir/dilato-check.1" || fail "dilato-check.1 has no ΔT_c: $(grep -n 'T_c' "$dir/dilato-check.1" | tail -1)"
bad=$(grep -l '??' "$dir"/*.1)
[ -z "$bad" ] || fail "'??' in: $bad ($(grep -h -m1 '??' $bad | head -1))"
if command -v man > /dev/null 2>&1; then
  LC_ALL=C.UTF-8 MANWIDTH=100 man -l "$dir/dilato-check.1" 2> /dev/null | grep -q 'ΔT_c' ||
    fail "man -l dilato-check.1 does not show ΔT_c"
fi
echo "manpages.sh: ok ($(ls "$dir"/*.1 | wc -l) pages)"
