# Damaged, forged and half-written inputs (docs/robustness.md): the corruption
# matrix and the forged checkpoints (test_corrupt), and process-level tests of the CLI
# (start-up signals, full disk, resume into a new folder).
# TIMEOUT 900: the matrix grew with schema 4's datasets and the verifier's physical
# checks; 89 s in a release build on a loaded 2-core machine, past 300 s under the
# sanitizers there (2026-12-25)
dl_add_c_test(test_corrupt SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_corrupt.c ARGS matrix
  LABELS "restart;robust" TIMEOUT 900)
add_test(NAME test_corrupt.forged COMMAND test_corrupt forged WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(test_corrupt.forged PROPERTIES TIMEOUT 300 LABELS "restart;robust"
  ENVIRONMENT "DILATO_SOURCE_DIR=${CMAKE_SOURCE_DIR};DILATO_BIN=$<TARGET_FILE:dilato_cli>")
# every metadata byte and every 16th data byte (about 50 minutes on 2 cores): only with
# -DDILATO_EXHAUSTIVE_TESTS=ON, so that the default suite stays within minutes
option(DILATO_EXHAUSTIVE_TESTS "Register the exhaustive corruption matrix (test_corrupt.exhaustive, ~50 min)" OFF)
if(DILATO_EXHAUSTIVE_TESTS)
  add_test(NAME test_corrupt.exhaustive COMMAND test_corrupt matrix --stride 1
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(test_corrupt.exhaustive PROPERTIES TIMEOUT 7200 LABELS "restart;robust;slow"
    ENVIRONMENT "DILATO_SOURCE_DIR=${CMAKE_SOURCE_DIR};DILATO_BIN=$<TARGET_FILE:dilato_cli>")
endif()

# A full disk on every path (tmpfs of 64 KiB .. 1 MiB; skipped where mounting is not possible).
add_test(NAME test_fulldisk COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_fulldisk.sh $<TARGET_FILE:dilato_cli>
  $<TARGET_FILE:series_compare> WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(test_fulldisk PROPERTIES TIMEOUT 300 LABELS "restart;robust" SKIP_RETURN_CODE 77)

# SIGTERM, SIGINT, SIGUSR1 during start-up and during a resume's start-up: exit 75.
add_test(NAME test_signals COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_signals.sh $<TARGET_FILE:dilato_cli>
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(test_signals PROPERTIES TIMEOUT 300 LABELS "restart;robust")

# resume CKPT --out NEWDIR carries the series along, or says what to copy.
add_test(NAME test_resume_out COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_resume_out.sh $<TARGET_FILE:dilato_cli>
  $<TARGET_FILE:series_compare> WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(test_resume_out PROPERTIES TIMEOUT 300 LABELS "restart;robust")

# The same command on a complete run folder touches nothing; without its series.h5 it
# puts the series back from the final checkpoint's copy.
add_test(NAME test_complete COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_complete.sh $<TARGET_FILE:dilato_cli>
  $<TARGET_FILE:series_compare> WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(test_complete PROPERTIES TIMEOUT 300 LABELS "restart;robust")

# Under ulimit -v: a run the limit cannot hold is refused up front with the amount; starved
# checks of checkpoints refuse the resume instead of calling good checkpoints damaged.
# Labelled slow: AddressSanitizer's reservations make ulimit -v meaningless.
add_test(NAME test_memlimit COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_memlimit.sh $<TARGET_FILE:dilato_cli>
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(test_memlimit PROPERTIES TIMEOUT 300 LABELS "restart;robust;slow")

# One writer per run folder (src/lock.c): two runs together, readers, SIGKILL, the
# requeue race, fake holders, the lease alone; HDF5_USE_FILE_LOCKING=FALSE throughout.
add_test(NAME test_lock COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_lock.sh $<TARGET_FILE:dilato_cli>
  $<TARGET_FILE:series_compare> WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(test_lock PROPERTIES TIMEOUT 300 LABELS "restart;robust")
# A sweep whose points are started twice: two `sweep local` on one folder, each point run once.
add_test(NAME test_lock_sweep COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_lock_sweep.sh $<TARGET_FILE:dilato_cli>
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(test_lock_sweep PROPERTIES TIMEOUT 300 LABELS "sweep;robust")
# Physically impossible states with consistent checksums (restart/validate.c): refused,
# naming dataset and grain; genuine states under both slip rules verify.
dl_add_c_test(test_validate SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_validate.c LABELS "restart;robust")
# `dilato check` and `dilato run` agree on every refusal of a grain file.
add_test(NAME test_check_run COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_check_run.sh $<TARGET_FILE:dilato_cli>
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(test_check_run PROPERTIES TIMEOUT 300 LABELS "scene;robust")
# Signals at 10..160 ms after exec (the static launcher covers the dynamic loader), during
# scene set-up, a grains file's parsing and a resume's loading: exit 75, folder resumable.
add_test(NAME test_lock_signals COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_lock_signals.sh $<TARGET_FILE:dilato_cli>
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# "slow": left out of the sanitizer pass of .ci/run, where the launcher cannot be linked
# statically (the sanitizers' run-time), so the dynamic loader's window this test
# measures is open there by construction
set_tests_properties(test_lock_signals PROPERTIES TIMEOUT 300 LABELS "restart;robust;slow")
