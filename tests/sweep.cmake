# Parameter sweeps (src/sweep.c, tools/dilato/cmd_sweep.c; owner: sweep).
# test_sweep: sweep files and sweep folders, nothing runs. sweep_local.sh: expand, run
# the points here (`sweep local`), stop and resume, status, analysis on the folder.
# sweep_slurm.sh: a job array on a real single-node Slurm (scripts/slurm-loopback.sh
# start); skipped (exit 77) when no Slurm answers.
dl_add_c_test(test_sweep SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep.c LABELS sweep TIMEOUT 60)
foreach(name sweep_local sweep_slurm)
  add_test(NAME ${name} COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/${name}.sh $<TARGET_FILE:dilato_cli>
    $<TARGET_FILE_DIR:dilato_cli> WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(${name} PROPERTIES TIMEOUT 300 LABELS sweep SKIP_RETURN_CODE 77
    ENVIRONMENT "DILATO_SOURCE_DIR=${CMAKE_SOURCE_DIR};OMP_WAIT_POLICY=passive")
endforeach()
# sweep_plan.sh: `dilato sweep plan` (pin, run stopped and continued, status, two runners,
# refusals) on two tiny sweeps, the second branching from the first's points.
add_test(NAME sweep_plan COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/sweep_plan.sh $<TARGET_FILE:dilato_cli>
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(sweep_plan PROPERTIES TIMEOUT 120 LABELS sweep ENVIRONMENT "OMP_WAIT_POLICY=passive")
# sweep_plan_campaign.sh: a campaign.sh folder stopped mid-run and continued by a plan.
add_test(NAME sweep_plan_campaign COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/sweep_plan_campaign.sh ${CMAKE_BINARY_DIR}
  ${CMAKE_SOURCE_DIR} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(sweep_plan_campaign PROPERTIES TIMEOUT 120 LABELS sweep ENVIRONMENT "OMP_WAIT_POLICY=passive")
