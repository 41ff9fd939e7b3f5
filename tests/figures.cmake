# Figures (owner: figures): study/paper-scale/figures/run.sh --quick deposits a small packing, branches
# five short scenes from it and every analysis tool, draws Figs. 1–5, then check.sh asserts that
# each PNG and TSV exists and that the robust numbers are sane (docs/figures.md).
# About 1 minute on 2 cores (THREADS=1: the scenes run one after the other).
if(TARGET dilato-compaction)
  find_program(DL_GNUPLOT gnuplot)
  if(DL_GNUPLOT)
    add_test(NAME figures_quick
      COMMAND sh -c "rm -rf \"$1\" && sh \"$0/study/paper-scale/figures/run.sh\" --quick \"$2\" \"$1\" && sh \"$0/study/paper-scale/figures/check.sh\" \"$1\""
              ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/figures-quick ${CMAKE_BINARY_DIR}
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(figures_quick PROPERTIES TIMEOUT 600 LABELS "figures;slow"
      ENVIRONMENT "THREADS=1")
    # the committed paper-scale tables redrawn without their series (a few seconds)
    add_test(NAME figures_committed
      COMMAND sh ${CMAKE_SOURCE_DIR}/tests/figures_committed.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}
              ${CMAKE_CURRENT_BINARY_DIR}/figures-committed)
    set_tests_properties(figures_committed PROPERTIES TIMEOUT 120 LABELS "figures;analysis")
  endif()
endif()
