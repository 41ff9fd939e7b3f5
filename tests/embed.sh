#!/bin/sh
# embed.sh MODE BUILD_DIR SOURCE_DIR WORK — dilato used by an outside project (tests/embed/).
#   install:      `cmake --install BUILD_DIR --prefix WORK/prefix`, then check the installed
#                 tree (programs, man pages, headers, libdilato.a/.so with its SONAME, CMake
#                 package, dilato.pc); build tests/embed with find_package(dilato), and
#                 tests/embed/main.c with `cc $(pkg-config --cflags --libs dilato)`, and
#                 examples/c with find_package(dilato); run all.
#   subdirectory: build tests/embed with add_subdirectory(SOURCE_DIR) (library only) and run it.
set -e
. "$(dirname "$0")/lib.sh"
mode=$1 build=$2 src=$3 work=$4
[ -n "$work" ] || { echo "usage: embed.sh install|subdirectory BUILD SOURCE WORK"; exit 2; }
dl_sanitized && dl_skip "a sanitizer build installs libraries that need the sanitizer runtime"
dl_workdir "$work"
cfg_quiet() { cmake "$@" > "$work/configure.log" 2>&1 || { cat "$work/configure.log"; fail "configure $*"; }; }
if [ "$mode" = install ]; then
  p=$work/prefix
  cmake --install "$build" --prefix "$p" > "$work/install.log" || fail "cmake --install"
  libdir=$(ls -d "$p"/lib*/ | head -1); libdir=${libdir%/}
  for f in bin/dilato bin/dilato-msd bin/dilato-compaction include/dilato/dilato.h \
           include/dilato/series.h include/dilato/run.h; do
    [ -e "$p/$f" ] || fail "not installed: $f"
  done
  [ -e "$libdir/libdilato.a" ] || fail "not installed: libdilato.a"
  [ -e "$libdir/cmake/dilato/dilatoConfig.cmake" ] || fail "no dilatoConfig.cmake"
  [ -e "$libdir/cmake/dilato/dilatoConfigVersion.cmake" ] || fail "no dilatoConfigVersion.cmake"
  [ -e "$libdir/pkgconfig/dilato.pc" ] || fail "no dilato.pc"
  if [ -e "$libdir/libdilato.so" ]; then
    soname=$(objdump -p "$libdir/libdilato.so" | awk '/SONAME/ {print $2}')
    echo "embed.sh: libdilato.so SONAME $soname"
    [ "$soname" = "libdilato.so.$DL_SOVERSION" ] || fail "SONAME $soname, expected libdilato.so.$DL_SOVERSION"
    nm -D --defined-only "$libdir/libdilato.so" | grep -q ' dl__' && fail "libdilato.so exports internal dl__ symbols"
    nm -D --defined-only "$libdir/libdilato.so" | grep -q ' T dl_sim_create$' || fail "libdilato.so lacks dl_sim_create"
    nm -D --defined-only "$libdir/libdilato.so" | grep -q ' T dl_run_open$' || fail "libdilato.so lacks dl_run_open"
  fi
  if command -v help2man > /dev/null; then
    for m in dilato dilato-run dilato-status dilato-export dilato-msd; do
      [ -e "$p/share/man/man1/$m.1" ] || fail "no man page $m.1"
    done
  fi
  "$p/bin/dilato" --version || fail "installed dilato --version"
  cfg_quiet -S "$src/tests/embed" -B "$work/user" -DCMAKE_PREFIX_PATH="$p"
  grep "dilato $DL_VERSION" "$work/configure.log" || true
  cmake --build "$work/user" > "$work/build.log" 2>&1 || { cat "$work/build.log"; fail "build (find_package)"; }
  "$work/user/user" || fail "user program (shared library)"
  "$work/user/user_static" || fail "user program (static library)"
  # the C examples as an installed user builds them (examples/c/README.md)
  cfg_quiet -S "$src/examples/c" -B "$work/examples" -DCMAKE_PREFIX_PATH="$p"
  cmake --build "$work/examples" > "$work/build.log" 2>&1 || { cat "$work/build.log"; fail "build examples/c (find_package)"; }
  "$work/examples/run_cycles" "$src/examples/c/tiny.cfg" "$work/examples/run" > "$work/examples/run.txt" &&
    "$work/examples/read_series" "$work/examples/run/series.h5" > /dev/null || fail "examples/c programs (installed library)"
  grep -q "^cycle 4 " "$work/examples/run.txt" || fail "examples/c run_cycles: no cycle 4"
  if command -v pkg-config > /dev/null; then
    PKG_CONFIG_PATH=$libdir/pkgconfig; export PKG_CONFIG_PATH
    [ "$(pkg-config --modversion dilato)" = "$DL_VERSION" ] || fail "pkg-config --modversion"
    # shellcheck disable=SC2046
    cc -o "$work/user_pc" "$src/tests/embed/main.c" $(pkg-config --cflags --libs dilato) \
       -Wl,-rpath,"$libdir" || fail "cc with pkg-config"
    "$work/user_pc" || fail "user program (pkg-config)"
    # shellcheck disable=SC2046
    cc -o "$work/user_pc_static" "$src/tests/embed/main.c" $(pkg-config --cflags dilato) \
       $(pkg-config --static --libs dilato | sed 's/-ldilato /-l:libdilato.a /') \
       || fail "cc with pkg-config --static"
    objdump -p "$work/user_pc_static" | grep -q 'NEEDED.*libdilato' && fail "--static linked libdilato.so"
    "$work/user_pc_static" || fail "user program (pkg-config --static)"
  fi
elif [ "$mode" = subdirectory ]; then
  # no optimisation: this checks the build system, and -O0 compiles the library 4x faster
  cfg_quiet -S "$src/tests/embed" -B "$work/user" -DDILATO_SOURCE="$src" -DDILATO_SHARED=OFF \
    -DCMAKE_BUILD_TYPE=Debug -DCMAKE_C_FLAGS_DEBUG=-O0
  grep -q "dilato_cli\|dilato-msd" "$work/user/Makefile" 2>/dev/null && fail "programs built as a subproject"
  cmake --build "$work/user" -j2 --target user > "$work/build.log" 2>&1 || { cat "$work/build.log"; fail "build (add_subdirectory)"; }
  "$work/user/user" || fail "user program (add_subdirectory)"
else
  echo "embed.sh: unknown mode $mode"; exit 2
fi
echo "embed.sh: $mode: ok"
