# The thread team (src/team.c, owner: team): the barrier's memory order and its sleeping
# path, 2–4 threads on however many cores; the CPU count from a made-up cgroup tree.
# test_team_cv builds team.c with the portable condition-variable sleep instead of the
# futex, so the fallback is tested on Linux too.
dl_add_c_test(test_team SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_team.c LABELS team TIMEOUT 120)
dl_add_c_test(test_team_cv SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_team.c ${PROJECT_SOURCE_DIR}/src/team.c
  LABELS team TIMEOUT 120)
target_compile_definitions(test_team_cv PRIVATE DL_BAR_NO_FUTEX)
# test_team_shrink: the measured shrink's probe plan (dl__team_decide) on made-up batches:
# a calm team is never probed, a held-up one probes at once and hands over to one thread.
dl_add_c_test(test_team_shrink SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_team_shrink.c LABELS team TIMEOUT 30)
