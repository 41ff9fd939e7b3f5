# Offline analysis (src/analysis, tools/analysis): pure functions against synthetic data
# with known answers, and one end-to-end run of every tool on a tiny written series.
if(TARGET dilato_analysis)
  foreach(t msd compaction profile pdf hotspots rattlers cg)
    dl_add_c_test(test_analysis_${t} SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_analysis_${t}.c
      LIBS dilato_analysis LABELS analysis)
  endforeach()
  dl_add_c_test(test_analysis_tools SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_analysis_tools.c
    LIBS dilato_analysis LABELS analysis
    ARGS $<TARGET_FILE:dilato-compaction> $<TARGET_FILE:dilato-profile> $<TARGET_FILE:dilato-msd>
         $<TARGET_FILE:dilato-pdf> $<TARGET_FILE:dilato-hotspots> $<TARGET_FILE:dilato-trajectory>)
  add_dependencies(test_analysis_tools dilato-compaction dilato-profile dilato-msd dilato-pdf
    dilato-hotspots dilato-trajectory)

  # Not a test: MSD speed (bench/msd_speed [N FRAMES REPEATS]); prints a table.
  add_executable(bench_msd_speed ${CMAKE_SOURCE_DIR}/bench/msd_speed.c)
  add_dependencies(bench_msd_speed dilato_githash)
  target_include_directories(bench_msd_speed PRIVATE ${DILATO_GEN_DIR})
  target_link_libraries(bench_msd_speed PRIVATE dilato_analysis)
endif()
# the targeted Fig. 4 analysis of docs/paper-scale.md (claim 11) on tables that obey the
# paper's master curve exactly; skipped (77) without numpy (.ci/run has it with h5py)
add_test(NAME targeted_diffusion
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/targeted_diffusion.sh ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/targeted-diffusion)
set_tests_properties(targeted_diffusion PROPERTIES LABELS "analysis" TIMEOUT 60 SKIP_RETURN_CODE 77)
# claim 4's table of docs/paper-scale.md (study/paper-scale/family-table.sh) on
# hand-made dilato-compaction tables
add_test(NAME family_table
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/family_table.sh ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/family-table)
set_tests_properties(family_table PROPERTIES LABELS "analysis" TIMEOUT 60)
# the packing statistics of targeted/equal-dT.sh sets (targeted/packings.sh) on hand-made
# summaries
add_test(NAME packings
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/packings.sh ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/packings)
set_tests_properties(packings PROPERTIES LABELS "analysis" TIMEOUT 60)
# where a collapse happens in the column (study/paper-scale/targeted/slices.sh, which is
# dilato-profile --between) on a series written with the public writer
add_executable(make_slices_series ${CMAKE_CURRENT_SOURCE_DIR}/make_slices_series.c)
target_link_libraries(make_slices_series PRIVATE dilato_series)
add_test(NAME targeted_slices
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/targeted_slices.sh ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/targeted-slices $<TARGET_FILE_DIR:dilato-profile>
          $<TARGET_FILE:make_slices_series>)
set_tests_properties(targeted_slices PROPERTIES LABELS "analysis" TIMEOUT 60)
# dilato-observables on the stored 0.1.0 series: its table, window summary and refusals
add_test(NAME observables_tool
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/observables_tool.sh $<TARGET_FILE:dilato-observables>
          ${CMAKE_CURRENT_SOURCE_DIR}/series/v0.1.0.h5 ${CMAKE_CURRENT_BINARY_DIR}/observables-tool)
set_tests_properties(observables_tool PROPERTIES LABELS analysis TIMEOUT 60)
# dilato-cg on a settled column written with output.contacts (tests/cg_column.sh): the
# momentum balance, the slice-profile limit, the tool's tables, map and width plateau,
# its refusals, and the map in ParaView when pvbatch is installed
if(TARGET dilato-cg)
  add_executable(cg_column ${CMAKE_CURRENT_SOURCE_DIR}/cg_column.c)
  target_link_libraries(cg_column PRIVATE dilato_analysis)
  add_test(NAME cg_column
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cg_column.sh $<TARGET_FILE:dilato_cli> $<TARGET_FILE:dilato-cg>
            $<TARGET_FILE:cg_column> ${CMAKE_CURRENT_BINARY_DIR}/cg-column)
  set_tests_properties(cg_column PROPERTIES LABELS "analysis" TIMEOUT 120
    ENVIRONMENT "DILATO_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
# dilato-msd --diameters (a size class of the packing) on a small column's series
if(TARGET dilato-msd)
  add_test(NAME msd_diameters
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/msd_diameters.sh $<TARGET_FILE:dilato_cli> $<TARGET_FILE:dilato-msd>
            ${CMAKE_CURRENT_BINARY_DIR}/msd-diameters)
  set_tests_properties(msd_diameters PROPERTIES LABELS "analysis" TIMEOUT 60)
endif()
