# bench/crash.cmake — bench/crash_states.sh --quick under ctest (LABELS bench): the
# crash-state enumeration of the final checkpoint transaction (the one where the
# enumeration found a series.h5 left without some of its frames by a crash after the
# final checkpoint; docs/robustness.md). bench/crash_states.sh without --quick runs every
# transaction with a wider bound (a few minutes).
if(TARGET crash_replay AND TARGET dl_fsrec)
  add_test(NAME bench_crash_states_quick
    COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/crash_states.sh --quick --build ${PROJECT_BINARY_DIR}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  # "slow": a benchmark's smoke test, left out of the sanitizer pass (test_crash_states runs there)
  set_tests_properties(bench_crash_states_quick PROPERTIES LABELS "bench;restart;robust;slow" TIMEOUT 300)
endif()
