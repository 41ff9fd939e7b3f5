# Command-line conventions (--version, help CMD) and watching a running run (dilato
# status, export and an analysis tool on its series, the rain-in ETA).
add_test(NAME cli_conventions
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_conventions.sh $<TARGET_FILE:dilato_cli>
          $<TARGET_FILE:dilato-compaction> ${CMAKE_CURRENT_BINARY_DIR}/cli-conventions)
set_tests_properties(cli_conventions PROPERTIES LABELS cli TIMEOUT 300
  ENVIRONMENT "OMP_WAIT_POLICY=passive;DILATO_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
