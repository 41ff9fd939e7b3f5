# dilato — C17 simulator of granular matter under thermal cycling.
# Works as a top-level project and from another project's add_subdirectory(dilato): every
# path is relative to this directory (CMAKE_CURRENT_SOURCE_DIR / PROJECT_*_DIR), never
# to the including project's. `cmake --install` installs the programs, their man pages,
# the public headers, libdilato (static and shared), a CMake package (dilato::dilato)
# and a pkg-config file (README.md, "Installing and linking").
cmake_minimum_required(VERSION 3.20)
project(dilato VERSION 0.2.0 LANGUAGES C)

if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(DILATO_TOP_LEVEL ON)
else()
  set(DILATO_TOP_LEVEL OFF)
endif()

set(CMAKE_C_STANDARD 17)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(DILATO_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
if(DILATO_TOP_LEVEL)
  set(CMAKE_C_FLAGS_RELEASE "-O3 -DNDEBUG")
  set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O3 -g -DNDEBUG")
endif()
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

option(DILATO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DILATO_NATIVE "Compile everything for this CPU (-march=native) instead of a portable x86-64 binary whose hot kernels pick AVX2 / AVX-512 at run time; the bits are the same either way (IEEE ops, no FMA)" OFF)
option(DILATO_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(DILATO_SHARED "Build (and install) the shared libdilato.so besides libdilato.a" ON)
option(DILATO_PROGRAMS "Build the dilato program and the analysis tools" ${DILATO_TOP_LEVEL})
option(DILATO_TESTS "Build the test suite and the benchmarks" ${DILATO_TOP_LEVEL})

# The version is written once, in include/dilato/dilato.h (DILATO_VERSION, dl_version()):
# the project version must agree with it.
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/include/dilato/dilato.h dl_hver
  REGEX "^#define DILATO_VERSION \"[0-9.]+\"")
string(REGEX REPLACE ".*\"([0-9.]+)\".*" "\\1" dl_hver "${dl_hver}")
if(NOT dl_hver STREQUAL PROJECT_VERSION)
  message(FATAL_ERROR "project VERSION ${PROJECT_VERSION} differs from DILATO_VERSION ${dl_hver} in include/dilato/dilato.h")
endif()

find_package(HDF5 REQUIRED COMPONENTS C)
find_package(GSL REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS C)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBCONFIG REQUIRED IMPORTED_TARGET libconfig)

# Determinism rules (DESIGN.md §3): no fast-math, no contraction into FMA. These flags are
# the project's own: every target defined below gets them (link_libraries), a project that
# includes dilato does not, and no installed target carries them.
add_library(dilato_flags INTERFACE)
target_compile_options(dilato_flags INTERFACE -Wall -Wextra -Wpedantic -ffp-contract=off
  -fno-fast-math -fno-math-errno)
target_compile_definitions(dilato_flags INTERFACE _POSIX_C_SOURCE=200809L _DEFAULT_SOURCE)
if(DILATO_NATIVE)
  # 256-bit vectors: on AVX-512 machines the contact pass is 12 % faster with 256-bit
  # than with 512-bit vectors (bench/README.md); bits are the same
  target_compile_options(dilato_flags INTERFACE -march=native -mprefer-vector-width=256)
  target_compile_definitions(dilato_flags INTERFACE DILATO_NATIVE=1)
endif()
if(DILATO_SANITIZE)
  target_compile_options(dilato_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(dilato_flags INTERFACE -fsanitize=address,undefined)
endif()
link_libraries($<BUILD_INTERFACE:dilato_flags>)

# The commit the library is built from, regenerated at every build (cmake/githash.cmake).
set(DILATO_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_target(dilato_githash
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR} -DOUT=${DILATO_GEN_DIR}/dilato_githash.h
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/githash.cmake
  BYPRODUCTS ${DILATO_GEN_DIR}/dilato_githash.h
  COMMENT "commit hash for dl_git_hash()")

set(DL_SRC ${CMAKE_CURRENT_SOURCE_DIR}/src)
set(DL_INC ${CMAKE_CURRENT_SOURCE_DIR}/include)
set(DL_SERIES_SOURCES ${DL_SRC}/status.c ${DL_SRC}/dl_fs.c ${DL_SRC}/h5.c ${DL_SRC}/sweep_dir.c ${DL_SRC}/series.c)
file(GLOB DL_CORE_SOURCES CONFIGURE_DEPENDS ${DL_SRC}/*.c ${CMAKE_CURRENT_SOURCE_DIR}/restart/*.c)
list(REMOVE_ITEM DL_CORE_SOURCES ${DL_SERIES_SOURCES})
# src/analysis/tool.c is the analysis programs' command-line plumbing, not library API
file(GLOB DL_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${DL_SRC}/analysis/*.c)
set(DL_ANALYSIS_LIB_SOURCES ${DL_ANALYSIS_SOURCES})
list(REMOVE_ITEM DL_ANALYSIS_LIB_SOURCES ${DL_SRC}/analysis/tool.c)

# ---- in-tree libraries (what the programs, tests and benchmarks link) ----
# The snapshot-series reader/writer: all that the analysis tools link against.
add_library(dilato_series STATIC ${DL_SERIES_SOURCES})
target_include_directories(dilato_series PUBLIC $<BUILD_INTERFACE:${DL_INC}> ${HDF5_INCLUDE_DIRS})
target_link_libraries(dilato_series PUBLIC hdf5::hdf5 ${HDF5_C_LIBRARIES} ZLIB::ZLIB m)

# The simulation library: src/ (physics, protocol) and restart/ (checkpoints).
add_library(dilato STATIC ${DL_CORE_SOURCES})
target_include_directories(dilato PUBLIC $<BUILD_INTERFACE:${DL_INC}> PRIVATE ${DL_SRC}
  ${CMAKE_CURRENT_SOURCE_DIR}/restart ${DILATO_GEN_DIR})
add_dependencies(dilato dilato_githash)
target_link_libraries(dilato PUBLIC dilato_series GSL::gsl ZLIB::ZLIB PkgConfig::LIBCONFIG
  OpenMP::OpenMP_C m)

# Offline analysis (links only the public series reader).
if(DL_ANALYSIS_SOURCES)
  add_library(dilato_analysis STATIC ${DL_ANALYSIS_SOURCES})
  target_include_directories(dilato_analysis PUBLIC ${DL_INC} ${DL_SRC}/analysis)
  target_link_libraries(dilato_analysis PUBLIC dilato_series GSL::gsl m)
  # --version of the tools: DILATO_GIT_HASH from the generated header
  add_dependencies(dilato_analysis dilato_githash)
  target_include_directories(dilato_analysis PRIVATE ${DILATO_GEN_DIR})
  # the tools draw their PNGs with gnuplot when it is on PATH at run time; without it they
  # write their tables and gnuplot scripts, warn once and exit 0
  find_program(DILATO_GNUPLOT gnuplot)
  if(DILATO_GNUPLOT)
    message(STATUS "gnuplot: ${DILATO_GNUPLOT} (the analysis tools draw PNGs)")
  else()
    message(STATUS "gnuplot: not found (the analysis tools will write tables and scripts only)")
  endif()
endif()

# ---- the installed library: one libdilato with the whole public API (include/dilato/) ----
set(DL_LIB_SOURCES ${DL_SERIES_SOURCES} ${DL_CORE_SOURCES} ${DL_ANALYSIS_LIB_SOURCES})
set(DL_LIB_TARGETS dilato_static)
add_library(dilato_static STATIC $<TARGET_OBJECTS:dilato_series> $<TARGET_OBJECTS:dilato>)
if(DL_ANALYSIS_LIB_SOURCES)
  # the analysis objects without tool.c (an object library of their own is not needed:
  # they are small and compiled once more here)
  target_sources(dilato_static PRIVATE ${DL_ANALYSIS_LIB_SOURCES})
endif()
if(DILATO_SHARED)
  add_library(dilato_shared SHARED ${DL_LIB_SOURCES})
  add_dependencies(dilato_shared dilato_githash)
  target_include_directories(dilato_shared PRIVATE ${DL_SRC} ${CMAKE_CURRENT_SOURCE_DIR}/restart
    ${DILATO_GEN_DIR} ${HDF5_INCLUDE_DIRS})
  # 0.x: every minor version may change the ABI, so the SONAME carries major.minor
  set_target_properties(dilato_shared PROPERTIES VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR} EXPORT_NAME dilato)
  target_compile_options(dilato_shared PRIVATE -fno-semantic-interposition)
  # export only the public API (dl_*), not the internals (dl__*)
  target_link_options(dilato_shared PRIVATE
    -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/cmake/dilato.map)
  set_target_properties(dilato_shared PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmake/dilato.map)
  list(APPEND DL_LIB_TARGETS dilato_shared)
endif()
foreach(t ${DL_LIB_TARGETS})
  set_target_properties(${t} PROPERTIES OUTPUT_NAME dilato
    ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/lib
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/lib)
  target_include_directories(${t} PUBLIC $<BUILD_INTERFACE:${DL_INC}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}> PRIVATE ${HDF5_INCLUDE_DIRS} ${DL_SRC}/analysis)
  target_link_libraries(${t} PRIVATE hdf5::hdf5 GSL::gsl ZLIB::ZLIB PkgConfig::LIBCONFIG
    OpenMP::OpenMP_C m)
endforeach()
if(NOT DILATO_SHARED)
  set_target_properties(dilato_static PROPERTIES EXPORT_NAME dilato)
endif()
if(DILATO_SHARED)
  add_library(dilato::dilato ALIAS dilato_shared)
  add_library(dilato::dilato_static ALIAS dilato_static)
else()
  add_library(dilato::dilato ALIAS dilato_static)
endif()

# ---- command-line programs ----
set(DL_PROGRAMS)
if(DILATO_PROGRAMS)
  file(GLOB DILATO_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/dilato/*.c)
  # the program itself lives in libexec/; `dilato` (dilato_cli) is the small static
  # launcher of tools/launcher/launcher.c, which blocks SIGTERM/SIGINT/SIGUSR1 before it
  # execs it, so that a signal during the dynamic loader's work is caught (exit 75)
  add_executable(dilato_main ${DILATO_CLI_SOURCES})
  set_target_properties(dilato_main PROPERTIES OUTPUT_NAME dilato
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/libexec)
  target_include_directories(dilato_main PRIVATE ${DL_SRC} ${CMAKE_CURRENT_SOURCE_DIR}/restart)
  # dilato_analysis: `dilato movie` draws with its raster module and uses its hot-spot rule
  target_link_libraries(dilato_main PRIVATE dilato dilato_analysis)
  install(TARGETS dilato_main RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/dilato)
  add_executable(dilato_cli ${CMAKE_CURRENT_SOURCE_DIR}/tools/launcher/launcher.c)
  set_target_properties(dilato_cli PROPERTIES OUTPUT_NAME dilato)
  file(RELATIVE_PATH DL_LAUNCHER_REL ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBEXECDIR}/dilato/dilato)
  target_compile_definitions(dilato_cli PRIVATE DL_LAUNCHER_INSTALLED="${DL_LAUNCHER_REL}")
  if(NOT DILATO_SANITIZE) # the sanitizers' run-time cannot be linked statically
    target_link_options(dilato_cli PRIVATE -static)
  endif()
  add_dependencies(dilato_cli dilato_main)
  list(APPEND DL_PROGRAMS dilato_cli)

  file(GLOB DILATO_ANALYSIS_TOOLS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/analysis/dilato-*.c)
  foreach(src ${DILATO_ANALYSIS_TOOLS})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE dilato_analysis)
    list(APPEND DL_PROGRAMS ${name})
  endforeach()
  install(TARGETS ${DL_PROGRAMS} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/manpages.cmake)
endif()

# The analysis tools draw their plots with gnuplot when it is on PATH at run time.
find_program(DILATO_GNUPLOT gnuplot)
if(DILATO_GNUPLOT)
  message(STATUS "gnuplot: ${DILATO_GNUPLOT} (the analysis tools will draw PNGs)")
else()
  message(STATUS "gnuplot: not found (the analysis tools will write their tables only)")
endif()

# ---- install: headers, libraries, CMake package, pkg-config ----
install(DIRECTORY ${DL_INC}/dilato DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS ${DL_LIB_TARGETS} EXPORT dilatoTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
set(DL_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/dilato)
install(EXPORT dilatoTargets NAMESPACE dilato:: DESTINATION ${DL_CMAKE_DIR})
configure_package_config_file(${CMAKE_CURRENT_SOURCE_DIR}/cmake/dilatoConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/dilatoConfig.cmake INSTALL_DESTINATION ${DL_CMAKE_DIR})
# 0.x: a newer minor version is not promised to be compatible
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/dilatoConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/dilatoConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/dilatoConfigVersion.cmake DESTINATION ${DL_CMAKE_DIR})
# dilato.pc finds its prefix from its own location (${pcfiledir}), so an installed tree
# can be moved and `cmake --install --prefix P` needs no reconfigure
file(RELATIVE_PATH DL_PC_TO_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" DL_PC_TO_PREFIX "${DL_PC_TO_PREFIX}")
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/cmake/dilato.pc.in ${CMAKE_CURRENT_BINARY_DIR}/dilato.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/dilato.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

if(DILATO_TESTS)
  enable_testing()
  add_subdirectory(tests)
  if(DILATO_FUZZ)
    add_subdirectory(tests/fuzz)
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
    add_subdirectory(bench)
  endif()
endif()
