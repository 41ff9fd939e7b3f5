#!/bin/sh
# cxx_headers.sh SOURCE_DIR LIBDILATO_SO WORK — compiles tests/cxx/main.cpp, a C++ program
# that includes every public header, with the system C++ compiler against the shared
# library, and runs it on a scene. Skipped (77) without a C++ compiler.
src=$1 lib=$2 work=$3
cxx=${CXX:-$(command -v c++ || command -v g++ || command -v clang++)}
[ -n "$cxx" ] || { echo "cxx_headers.sh: skipped: no C++ compiler"; exit 77; }
rm -rf "$work" && mkdir -p "$work" || exit 1
libdir=$(dirname "$lib")
# a sanitizer build's library needs the sanitizer runtime first in the program
san=
case "$DILATO_SANITIZED" in ON|1|TRUE|YES|on|true|yes) san="-fsanitize=address,undefined" ;; esac
"$cxx" -std=c++17 -Wall -Wextra -Werror $san -I"$src/include" "$src/tests/cxx/main.cpp" \
  -o "$work/cxx_headers" "$lib" -Wl,-rpath,"$libdir" || { echo "cxx_headers.sh: FAIL: build"; exit 1; }
"$work/cxx_headers" "$src/examples/quick/quick.cfg" || { echo "cxx_headers.sh: FAIL: run"; exit 1; }
echo "cxx_headers: ok"
