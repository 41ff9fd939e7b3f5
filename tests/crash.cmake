# tests/crash.cmake — every crash state of a checkpoint transaction, built from a trace of
# the run's file-system operations and proved (docs/robustness.md, "Crash states of a
# checkpoint transaction"): the recording shim (an LD_PRELOAD module, no new package for
# CI), the replayer, and the test over the mid-run transaction (it prunes the first
# checkpoint). bench/crash_states.sh runs every transaction of the run with a wider bound.
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  find_package(Threads)
  add_library(dl_fsrec MODULE ${CMAKE_CURRENT_SOURCE_DIR}/crash/fsrec.c)
  # without the project's flags target (link_libraries): in a sanitizer build the shim wraps
  # the sanitizers' interceptors and must not need their run-time (it is preloaded into
  # sh and the other programs of the checks too)
  set_property(TARGET dl_fsrec PROPERTY LINK_LIBRARIES ${CMAKE_DL_LIBS})
  target_compile_options(dl_fsrec PRIVATE -Wall -Wextra -Wpedantic)
  if(Threads_FOUND)
    target_link_libraries(dl_fsrec PRIVATE Threads::Threads)
  endif()
  add_executable(crash_replay ${CMAKE_CURRENT_SOURCE_DIR}/crash/crash_replay.c)
  # about 15 s on 2 loaded cores: ~11 000 crash states, 14 of them run
  add_test(NAME test_crash_states COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/crash/crash_states.sh
    $<TARGET_FILE:dilato_cli> $<TARGET_FILE:series_compare> $<TARGET_FILE:crash_replay> $<TARGET_FILE:dl_fsrec>
    --ckpt 2 WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(test_crash_states PROPERTIES TIMEOUT 300 LABELS "restart;robust")
endif()
