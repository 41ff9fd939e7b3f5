# The command line's rough edges (inspect's errors, -h/-V of every program, the --version
# form, help help, DILATO_ISA): tests/cli_edges.sh, no simulation.
add_test(NAME cli_edges
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_edges.sh $<TARGET_FILE_DIR:dilato_cli>
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cli-edges)
set_tests_properties(cli_edges PROPERTIES LABELS cli TIMEOUT 60)
