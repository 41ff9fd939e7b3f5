# The C examples of examples/c/ (owner: examples): built with the library of this build
# and run in three steps on the tiny scene examples/c/tiny.cfg (tests/examples_c.sh):
# a run with φ per cycle, a branch of it at another amplitude, and the series of both read
# back with the public reader. About a second each.
add_subdirectory(${PROJECT_SOURCE_DIR}/examples/c ${PROJECT_BINARY_DIR}/examples/c)
foreach(step run branch series)
  add_test(NAME examples_c_${step}
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/examples_c.sh ${step} $<TARGET_FILE_DIR:run_cycles>
            ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/examples-c)
  set_tests_properties(examples_c_${step} PROPERTIES LABELS examples TIMEOUT 120
    ENVIRONMENT "OMP_WAIT_POLICY=passive")
endforeach()
set_tests_properties(examples_c_run PROPERTIES FIXTURES_SETUP examples_c)
set_tests_properties(examples_c_branch PROPERTIES FIXTURES_REQUIRED examples_c
  FIXTURES_SETUP examples_c_branch)
set_tests_properties(examples_c_series PROPERTIES FIXTURES_REQUIRED "examples_c;examples_c_branch")
