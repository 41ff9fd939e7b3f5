#!/bin/sh
# install-deps.sh — Debian packages dilato needs to build, test and plot (run as root).
# Used by the README's first command and by .ci/run, so both install the same set.
set -e
PKGS="cmake make gcc pkg-config libhdf5-dev hdf5-tools zlib1g-dev libgsl-dev libconfig-dev \
gnuplot-nox libxml2-utils help2man"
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
