# examples/quick/run.sh (the README's first command) end to end, without and with gnuplot.
# Labelled slow: the sanitizer pass of .ci/run leaves it out (the whole chain, 2 min there).
add_test(NAME quick_example
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/quick_example.sh $<TARGET_FILE_DIR:dilato_cli>
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/quick-example)
set_tests_properties(quick_example PROPERTIES LABELS "examples;slow" TIMEOUT 300
  ENVIRONMENT "OMP_WAIT_POLICY=passive")
