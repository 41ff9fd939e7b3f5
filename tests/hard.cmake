# Robustness (owner: robustness; docs/robustness.md): the stability suite at quick sizes
# (one ctest entry per case of test_hard.c), the replay of the fuzz seed corpora through
# the fuzz targets' entry points (no libFuzzer needed), and the command-line scripts in
# tests/cli.cmake. Full sizes: bench/hard/run.sh.
set(DL_HARD_GROUPS stiff soft dt_near dt_edge dt_past dT_large dT_small mu0 mu1 kt100 ktkn
  mono poly50 tall touching cellbound corners resting same_pos stop_threads)
dl_add_c_test(test_hard SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_hard.c LIBS dilato GSL::gsl
  ARGS stiff LABELS hard)
set_tests_properties(test_hard PROPERTIES ENVIRONMENT "DILATO_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
list(REMOVE_ITEM DL_HARD_GROUPS stiff)
foreach(group ${DL_HARD_GROUPS})
  add_test(NAME test_hard.${group} COMMAND test_hard ${group}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(test_hard.${group} PROPERTIES TIMEOUT 300 LABELS hard
    ENVIRONMENT "DILATO_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endforeach()
set_tests_properties(test_hard.tall PROPERTIES LABELS "hard;slow")

# Seed corpora replayed through the fuzz targets in an ordinary build (and under
# ASan/UBSan in the sanitizer pass): a crash the fuzzer once found stays fixed.
set(DL_FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
foreach(t scene checkpoint series)
  dl_add_c_test(fuzz_replay_${t}
    SOURCES ${DL_FUZZ_DIR}/fuzz_${t}.c ${DL_FUZZ_DIR}/replay.c
    ARGS ${DL_FUZZ_DIR}/corpus_${t} LABELS "hard;fuzz")
  set_tests_properties(fuzz_replay_${t} PROPERTIES
    ENVIRONMENT "DILATO_SOURCE_DIR=${CMAKE_SOURCE_DIR};DILATO_FUZZ_BASEDIR=${DL_FUZZ_DIR}/corpus_scene")
endforeach()
