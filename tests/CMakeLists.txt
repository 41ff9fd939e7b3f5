# Tests: every area registers its own tests in tests/<area>.cmake (one owner each).
# OMP_WAIT_POLICY=passive: tests share the cores (ctest -j2), and spinning OpenMP threads
# waiting for a descheduled peer make 2-thread tests crawl; results do not depend on it.
# Helper: dl_add_c_test(NAME SOURCES... [LIBS ...]) builds tests/NAME and registers it.
function(dl_add_c_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;ARGS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/restart
    ${PROJECT_SOURCE_DIR}/tests)
  if(T_LIBS)
    target_link_libraries(${name} PRIVATE ${T_LIBS})
  else()
    target_link_libraries(${name} PRIVATE dilato)
  endif()
  add_test(NAME ${name} COMMAND ${name} ${T_ARGS} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT}
    ENVIRONMENT "DILATO_SOURCE_DIR=${PROJECT_SOURCE_DIR};DILATO_BIN=$<TARGET_FILE:dilato_cli>;OMP_WAIT_POLICY=passive")
  if(T_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}")
  endif()
endfunction()

file(GLOB DL_TEST_AREAS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(area ${DL_TEST_AREAS})
  include(${area})
endforeach()
# DILATO_TEAM_SHRINK=0: a test that asks for a team runs that team also on a busy machine
# (the library would otherwise run one thread while one thread is measured faster;
# bits unchanged either way, but a 2-thread test must test two threads).
get_property(dl__tests DIRECTORY PROPERTY TESTS)
foreach(t ${dl__tests})
  set_property(TEST ${t} APPEND PROPERTY ENVIRONMENT "DILATO_TEAM_SHRINK=0")
endforeach()
