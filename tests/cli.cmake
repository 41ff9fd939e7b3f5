# Command-line robustness (owner: robustness; docs/robustness.md): bad options, missing
# files, unwritable output, refused scenes, provoked NaN / escape / overlap with their
# post-mortem checkpoints, a full disk (tmpfs; skipped without mount permission).
file(GLOB DL_CLI_SCRIPTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_cli*.sh)
foreach(script ${DL_CLI_SCRIPTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME ${name} COMMAND sh ${script} $<TARGET_FILE:dilato_cli>
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(${name} PROPERTIES TIMEOUT 300 LABELS "hard;cli"
    ENVIRONMENT "DILATO_SOURCE_DIR=${CMAKE_SOURCE_DIR};DILATO_BIN=$<TARGET_FILE:dilato_cli>")
endforeach()
