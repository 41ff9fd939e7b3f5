# bench/energy.cmake — what the energy budget costs when on (bench/energy_cost.c); never
# run by ctest (docs/analysis.md, "The energy budget", quotes its figures).
add_executable(bench_energy_cost ${CMAKE_CURRENT_LIST_DIR}/energy_cost.c)
target_link_libraries(bench_energy_cost PRIVATE dilato)
set_target_properties(bench_energy_cost PROPERTIES OUTPUT_NAME energy_cost)
