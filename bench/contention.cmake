# bench/contention.cmake — bench/contention --quick under ctest (LABELS bench): the
# contention benchmark runs (a 1000-grain packing made on the spot, one busy neighbour
# that it starts and kills), and the 1- and 2-thread states agree. It checks that the
# benchmark works, never a timing.
find_program(DL_PYTHON3 NAMES python3)
if(DL_PYTHON3)
  add_test(NAME bench_contention_quick
    COMMAND ${DL_PYTHON3} ${CMAKE_CURRENT_LIST_DIR}/contention --quick --build ${PROJECT_BINARY_DIR}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  # "slow": a benchmark's smoke test, left out of the sanitizer pass (bench/throughput
  # does not free its packing before exit, which LeakSanitizer reports)
  set_tests_properties(bench_contention_quick PROPERTIES LABELS "bench;slow" TIMEOUT 120
    ENVIRONMENT "OMP_WAIT_POLICY=passive")
endif()
