# libFuzzer targets (DILATO_FUZZ=ON, clang only): the scene parser, the checkpoint
# reader and the snapshot-series reader. The whole library is built with coverage
# instrumentation and ASan + UBSan (-fsanitize=fuzzer-no-link,address,undefined); each
# target links libFuzzer's main. Run them with bench/fuzz.sh (about a minute each).
#   CC=clang-14 cmake -S . -B build-fuzz -DDILATO_FUZZ=ON -DCMAKE_BUILD_TYPE=Debug \
#     -DCMAKE_C_FLAGS_DEBUG="-O1 -g" && cmake --build build-fuzz -j1   (-O3 + ASan + coverage
#     instrumentation of force.c takes more than ten minutes)
if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DILATO_FUZZ=ON needs clang (e.g. CC=clang-14), not ${CMAKE_C_COMPILER_ID}")
endif()
target_compile_options(dilato_flags INTERFACE -fsanitize=fuzzer-no-link,address,undefined
  -fno-omit-frame-pointer -g)
target_link_options(dilato_flags INTERFACE -fsanitize=address,undefined)
# The scene and series targets build from their own sources only (fast to instrument);
# the checkpoint target needs the whole library.
add_executable(fuzz_scene ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_scene.c ${CMAKE_SOURCE_DIR}/src/scene.c
  ${CMAKE_SOURCE_DIR}/src/status.c)
target_include_directories(fuzz_scene PRIVATE ${CMAKE_SOURCE_DIR}/include)
target_link_libraries(fuzz_scene PRIVATE dilato_flags PkgConfig::LIBCONFIG m)
add_executable(fuzz_series ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_series.c)
target_link_libraries(fuzz_series PRIVATE dilato_series)
add_executable(fuzz_checkpoint ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_checkpoint.c)
target_link_libraries(fuzz_checkpoint PRIVATE dilato)
target_include_directories(fuzz_checkpoint PRIVATE ${CMAKE_SOURCE_DIR}/restart)
foreach(t scene checkpoint series)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
endforeach()
