# An outside project that uses dilato, built by tests/embed.sh in two ways:
#   -DDILATO_SOURCE=<dilato source dir>  add_subdirectory(dilato) from a source tree
#   (otherwise)                          find_package(dilato) from an installed tree
#                                        (CMAKE_PREFIX_PATH = the install prefix)
# Its program runs a 60-grain scene through the public API only (main.c), also as a
# run in a run folder (dl_run: stop, reopen).
cmake_minimum_required(VERSION 3.20)
project(dilato_user LANGUAGES C)
if(DILATO_SOURCE)
  add_subdirectory(${DILATO_SOURCE} dilato)
else()
  find_package(dilato 0.2 REQUIRED)
  message(STATUS "dilato ${dilato_VERSION} from ${dilato_DIR}")
endif()
add_executable(user main.c)
target_link_libraries(user PRIVATE dilato::dilato)
if(TARGET dilato::dilato_static)
  add_executable(user_static main.c)
  target_link_libraries(user_static PRIVATE dilato::dilato_static)
endif()
