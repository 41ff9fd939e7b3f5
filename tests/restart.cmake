# Restart files (restart/, owner: restart): round trip, bit-identical resume at 1 and 2
# threads, refusal of bad files, checkpoint folder, fault-injection kill, v1 fixture,
# and process-level tests of `dilato run` resuming (shell scripts).
set(DL_RESTART_GROUPS roundtrip deposit cycle1 cycle2 threads bad latest fault fixture fixture_v2 fixture_v4 fixture_v5)
dl_add_c_test(test_restart SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_restart.c ARGS roundtrip
  LABELS restart)
list(REMOVE_ITEM DL_RESTART_GROUPS roundtrip)
foreach(group ${DL_RESTART_GROUPS})
  add_test(NAME test_restart.${group} COMMAND test_restart ${group}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(test_restart.${group} PROPERTIES TIMEOUT 300 LABELS restart
    ENVIRONMENT "DILATO_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endforeach()

# dl_sim_state_digest: every stored field counts, in id order, whatever the thread count.
dl_add_c_test(test_state_hash SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_state_hash.c LABELS restart)
# The state field table (src/state_fields.c) against struct dl__state and restart/SCHEMA.md.
dl_add_c_test(test_state_fields SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_state_fields.c LABELS restart TIMEOUT 30)

# The program that wrote restart/fixtures/v1-cycle.h5 (kept to document and regenerate
# the fixture's hash file; a released fixture .h5 is never regenerated).
add_executable(restart_make_fixture ${CMAKE_SOURCE_DIR}/restart/fixtures/make_v1.c)
target_link_libraries(restart_make_fixture PRIVATE dilato)
# ... and the one that wrote restart/fixtures/v2-cycle.h5 (schema 2: root attributes checksummed).
add_executable(restart_make_fixture_v2 ${CMAKE_SOURCE_DIR}/restart/fixtures/make_v2.c)
target_link_libraries(restart_make_fixture_v2 PRIVATE dilato)
# ... and restart/fixtures/v4-cycle.h5 (schema 4: the slip rule "never", the energy budget's sums).
add_executable(restart_make_fixture_v4 ${CMAKE_SOURCE_DIR}/restart/fixtures/make_v4.c)
target_link_libraries(restart_make_fixture_v4 PRIVATE dilato)
# ... and restart/fixtures/v5-cycle.h5 (schema 5: contact.kt_scaling "reff" under the rule "never").
add_executable(restart_make_fixture_v5 ${CMAKE_SOURCE_DIR}/restart/fixtures/make_v5.c)
target_link_libraries(restart_make_fixture_v5 PRIVATE dilato)

# Cost of one checkpoint of a paper-sized state (not a test; run by hand).
if(EXISTS ${CMAKE_SOURCE_DIR}/bench/checkpoint_cost.c)
  add_executable(bench_checkpoint_cost ${CMAKE_SOURCE_DIR}/bench/checkpoint_cost.c)
  target_include_directories(bench_checkpoint_cost PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}/restart)
  target_link_libraries(bench_checkpoint_cost PRIVATE dilato)
endif()

# Two snapshot series compared frame by frame and bit by bit (restart_kill.sh).
add_executable(series_compare ${CMAKE_CURRENT_SOURCE_DIR}/series_compare.c)
target_link_libraries(series_compare PRIVATE dilato)

# The library's run loop (include/dilato/run.h) through its public API: open, advance,
# stop, close, reopen, continue, against a straight run (state hash, final checkpoint,
# every series frame).
dl_add_c_test(test_run SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_run.c ARGS $<TARGET_FILE:series_compare>
  LABELS restart)
dl_add_c_test(test_run_rate SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_run_rate.c LABELS restart TIMEOUT 30)

# Process-level: `dilato run` killed (SIGTERM, kill -9) and resumed gives the same state.
file(GLOB DL_RESTART_SCRIPTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/restart_*.sh)
foreach(script ${DL_RESTART_SCRIPTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME ${name} COMMAND sh ${script} $<TARGET_FILE:dilato_cli> $<TARGET_FILE:series_compare>
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(${name} PROPERTIES TIMEOUT 300 LABELS restart
    ENVIRONMENT "DILATO_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endforeach()

# Branching (grains.from, src/branch.c): a run that starts from another run's checkpoint.
dl_add_c_test(test_branch SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_branch.c ARGS equal LABELS restart)
foreach(group resume change refuse)
  add_test(NAME test_branch.${group} COMMAND test_branch ${group} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(test_branch.${group} PROPERTIES TIMEOUT 300 LABELS restart)
endforeach()

# The paper campaign's driver on tiny stand-in sweeps (tests/campaign/).
add_test(NAME campaign_smoke COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/campaign_smoke.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# (label slow: the shell driver is what it tests; under the sanitizers its runs outlast its waits)
set_tests_properties(campaign_smoke PROPERTIES TIMEOUT 400 LABELS "restart;slow")
