#!/bin/sh
# export_frames.sh DILATO SOURCE_DIR WORK — `dilato export --frames` on the 3-frame series
# fixture tests/series/v0.1.0.h5: ranges inside the series write exactly their frames; a
# frame past either end, or a range that selects none (99, 20:30, 5:2, -9, 3:), is refused
# with exit 2, a message naming the range and the frames the series has, and no file.
. "$(dirname "$0")/lib.sh"
dilato=$1 src=$2 work=$3
dl_workdir "$work"
s=$src/tests/series/v0.1.0.h5
frames() { grep -c '^ITEM: TIMESTEP' "$1"; }
for r in ":3" "0:" "1:3" "-1:" ":-1" "2" "-3" "0:1"; do
  case $r in :3|0:) want=3 ;; 1:3|:-1) want=2 ;; *) want=1 ;; esac
  "$dilato" export "$s" --format lammps --frames "$r" --out ok.lammpstrj 2> e.txt ||
    fail "--frames $r: exit $?: $(cat e.txt)"
  [ "$(frames ok.lammpstrj)" = $want ] || fail "--frames $r wrote $(frames ok.lammpstrj) frames, not $want"
done
for r in 99 3 -4 20:30 5:2 2:1 1:1 3: -9: 0:4; do
  rm -f bad.xyz
  "$dilato" export "$s" --format xyz --frames "$r" --out bad.xyz 2> e.txt
  rc=$?
  [ $rc -eq 2 ] || fail "--frames $r on 3 frames: exit $rc, expected 2 ($(cat e.txt))"
  grep -q -- "--frames $r: .*v0.1.0.h5 has 3 frames, 0\.\.2" e.txt || fail "--frames $r: message: $(cat e.txt)"
  [ ! -e bad.xyz ] || fail "--frames $r: wrote bad.xyz"
done
echo "export_frames.sh: refused: $(head -1 e.txt)"
echo "export_frames.sh: ok"
