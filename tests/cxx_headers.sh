#!/bin/sh
# cxx_headers.sh SOURCE_DIR LIBDILATO_SO WORK — compiles tests/cxx/main.cpp, a C++ program
# that includes every public header, with the system C++ compiler against the shared
# library, and runs it on a scene. Skipped (77) without a C++ compiler.
. "$(dirname "$0")/lib.sh"
src=$1 lib=$2 work=$3
cxx=${CXX:-$(command -v c++ || command -v g++ || command -v clang++)}
[ -n "$cxx" ] || dl_skip "no C++ compiler"
dl_workdir "$work"
libdir=$(dirname "$lib")
# a sanitizer build's library needs the sanitizer runtime first in the program
san=
dl_sanitized && san="-fsanitize=address,undefined"
"$cxx" -std=c++17 -Wall -Wextra -Werror $san -I"$src/include" "$src/tests/cxx/main.cpp" \
  -o "$work/cxx_headers" "$lib" -Wl,-rpath,"$libdir" || fail "build"
"$work/cxx_headers" "$src/examples/quick/quick.cfg" || fail "run"
echo "cxx_headers: ok"
