# dilato — C17 simulator of granular matter under thermal cycling.
cmake_minimum_required(VERSION 3.20)
project(dilato VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 17)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_C_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O3 -g -DNDEBUG")

option(DILATO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DILATO_NATIVE "Tune for this CPU (-march=native): vectorises the contact pass; results are bit-identical to a portable build (IEEE ops, no FMA); turn OFF for valgrind" ON)
option(DILATO_FUZZ "Build libFuzzer targets (needs clang)" OFF)

find_package(HDF5 REQUIRED COMPONENTS C)
find_package(GSL REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS C)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBCONFIG REQUIRED IMPORTED_TARGET libconfig)

# Determinism rules (DESIGN.md §3): no fast-math, no contraction into FMA.
add_library(dilato_flags INTERFACE)
target_compile_options(dilato_flags INTERFACE -Wall -Wextra -Wpedantic -ffp-contract=off
  -fno-fast-math -fno-math-errno)
target_compile_definitions(dilato_flags INTERFACE _POSIX_C_SOURCE=200809L _DEFAULT_SOURCE)
if(DILATO_NATIVE)
  # 256-bit vectors: on the AVX-512 machines we run on, the contact pass is 12 % faster
  # with 256-bit than with 512-bit vectors (bench/README.md); bits are the same
  target_compile_options(dilato_flags INTERFACE -march=native -mprefer-vector-width=256)
endif()
if(DILATO_SANITIZE)
  target_compile_options(dilato_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(dilato_flags INTERFACE -fsanitize=address,undefined)
endif()

# The commit the library is built from, regenerated at every build (cmake/githash.cmake).
set(DILATO_GEN_DIR ${CMAKE_BINARY_DIR}/generated)
add_custom_target(dilato_githash
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${DILATO_GEN_DIR}/dilato_githash.h
          -P ${CMAKE_SOURCE_DIR}/cmake/githash.cmake
  BYPRODUCTS ${DILATO_GEN_DIR}/dilato_githash.h
  COMMENT "commit hash for dl_git_hash()")

# The snapshot-series reader/writer: all that the analysis tools link against.
add_library(dilato_series STATIC src/status.c src/series.c)
target_include_directories(dilato_series PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_link_libraries(dilato_series PUBLIC dilato_flags hdf5::hdf5 m)
target_include_directories(dilato_series PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(dilato_series PUBLIC ${HDF5_C_LIBRARIES})

# The simulation library: src/ (physics, protocol) and restart/ (checkpoints).
file(GLOB DILATO_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.c ${CMAKE_SOURCE_DIR}/restart/*.c)
list(REMOVE_ITEM DILATO_LIB_SOURCES ${CMAKE_SOURCE_DIR}/src/status.c ${CMAKE_SOURCE_DIR}/src/series.c)
add_library(dilato STATIC ${DILATO_LIB_SOURCES})
target_include_directories(dilato PUBLIC ${CMAKE_SOURCE_DIR}/include PRIVATE ${CMAKE_SOURCE_DIR}/src
  ${CMAKE_SOURCE_DIR}/restart)
add_dependencies(dilato dilato_githash)
target_include_directories(dilato PRIVATE ${DILATO_GEN_DIR})
target_link_libraries(dilato PUBLIC dilato_series dilato_flags GSL::gsl ZLIB::ZLIB
  PkgConfig::LIBCONFIG OpenMP::OpenMP_C m)

# Offline analysis (links only the public series reader).
file(GLOB DILATO_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/analysis/*.c)
if(DILATO_ANALYSIS_SOURCES)
  add_library(dilato_analysis STATIC ${DILATO_ANALYSIS_SOURCES})
  target_include_directories(dilato_analysis PUBLIC ${CMAKE_SOURCE_DIR}/include ${CMAKE_SOURCE_DIR}/src/analysis)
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

# Command-line programs.
file(GLOB DILATO_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tools/dilato/*.c)
add_executable(dilato_cli ${DILATO_CLI_SOURCES})
set_target_properties(dilato_cli PROPERTIES OUTPUT_NAME dilato)
target_include_directories(dilato_cli PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}/restart)
target_link_libraries(dilato_cli PRIVATE dilato)

file(GLOB DILATO_ANALYSIS_TOOLS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tools/analysis/dilato-*.c)
foreach(src ${DILATO_ANALYSIS_TOOLS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE dilato_analysis)
endforeach()

install(TARGETS dilato_cli RUNTIME DESTINATION bin)

enable_testing()
add_subdirectory(tests)
if(DILATO_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(EXISTS ${CMAKE_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
