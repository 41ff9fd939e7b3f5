# bench/bench.cmake — the effects and accuracy benchmarks (bench/README.md).
# Built with the project; only accuracy's --quick variant runs under ctest (LABELS bench):
# it asserts convergence facts (restitution error shrinks with dt, within 1 % at t_c/50,
# energy drift shrinks with dt), never timings.
foreach(b effects accuracy)
  add_executable(bench_${b} ${CMAKE_CURRENT_LIST_DIR}/${b}.c)
  target_link_libraries(bench_${b} PRIVATE dilato GSL::gsl m)
  set_target_properties(bench_${b} PROPERTIES OUTPUT_NAME ${b})
endforeach()
add_test(NAME bench_accuracy_quick
         COMMAND bench_accuracy --quick --cache ${CMAKE_CURRENT_BINARY_DIR}/accuracy-cache
                 --data ${CMAKE_CURRENT_BINARY_DIR}/accuracy-quick)
set_tests_properties(bench_accuracy_quick PROPERTIES LABELS bench TIMEOUT 300)
