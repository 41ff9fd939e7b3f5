# The C examples (README.md here): three programs against dilato's public API.
# Two ways to build them:
#   - as a project of its own against an installed dilato:
#       cmake -S examples/c -B build-examples -DCMAKE_PREFIX_PATH=/opt/dilato
#       cmake --build build-examples
#   - inside dilato's own build, which adds this folder (tests/examples_c.cmake) and
#     runs the programs under ctest (label "examples"); dilato::dilato is then the
#     library of that build, the same target an installed tree exports.
cmake_minimum_required(VERSION 3.20)
project(dilato_examples LANGUAGES C)
if(NOT TARGET dilato::dilato)
  find_package(dilato 0.2 REQUIRED)
endif()
foreach(ex run_cycles branch_run read_series)
  add_executable(${ex} ${ex}.c)
  set_target_properties(${ex} PROPERTIES C_STANDARD 17 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_link_libraries(${ex} PRIVATE dilato::dilato)
endforeach()
