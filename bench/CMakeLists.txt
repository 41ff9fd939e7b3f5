# Benchmarks: built with the project, never run by ctest (performance figures live here,
# not in timed tests). bench/run_*.sh drive them; see bench/README.md.
foreach(b make_packing throughput)
  add_executable(bench_${b} ${b}.c)
  target_link_libraries(bench_${b} PRIVATE dilato)
  set_target_properties(bench_${b} PROPERTIES OUTPUT_NAME ${b})
endforeach()
file(GLOB DL_BENCH_AREAS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(area ${DL_BENCH_AREAS})
  include(${area})
endforeach()
