#!/bin/sh
# install-deps.sh [--readers] — Debian packages dilato needs to build, test and plot (run
# as root). Used by the README's first command and by .ci/run, so both install the same set.
# --readers adds the outside readers the test outside_readers opens dilato's files with
# (docs/series.md, "Outside readers"): h5py, ASE, MDAnalysis, and ParaView with pvbatch
# run headless under xvfb-run (xauth: xvfb-run needs it; it is only a Recommends of xvfb),
# and ffmpeg, which `dilato movie` encodes MP4 and GIF movies with (test movie).
# ParaView is large: about 100 MB to download, 1.2 GB on disk, 2 minutes.
set -e
PKGS="cmake make gcc pkg-config libhdf5-dev hdf5-tools zlib1g-dev libgsl-dev libconfig-dev \
gnuplot-nox libxml2-utils help2man"
for a in "$@"; do
  case $a in
    --readers) PKGS="$PKGS python3-h5py python3-ase python3-mdanalysis paraview python3-paraview xvfb xauth ffmpeg" ;;
    *) echo "install-deps.sh: unknown option $a (usage: install-deps.sh [--readers])" >&2; exit 2 ;;
  esac
done
missing=""
for p in $PKGS; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get -o DPkg::Lock::Timeout=300 update -qq
  apt-get -o DPkg::Lock::Timeout=300 install -y -qq --no-install-recommends $missing
fi
echo "install-deps: all of: $PKGS"
