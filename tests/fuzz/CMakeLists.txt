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
foreach(t scene checkpoint series)
  add_executable(fuzz_${t} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${t}.c)
  target_link_libraries(fuzz_${t} PRIVATE dilato)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
endforeach()
