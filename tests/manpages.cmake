# Man pages (cmake/manpages.cmake): non-ASCII text survives help2man.
if(DILATO_PROGRAMS)
  add_test(NAME manpages COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/manpages.sh ${PROJECT_BINARY_DIR}/man/man1)
  set_tests_properties(manpages PROPERTIES LABELS cli TIMEOUT 60 SKIP_RETURN_CODE 77)
endif()
