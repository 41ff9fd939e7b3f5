# Physics tests (owner: physics). Each compares the engine with an independent reference:
# see docs/physics-tests.md for the reference, tolerance and reason of every check.
dl_add_c_test(test_law SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_law.c LABELS physics TIMEOUT 60)
dl_add_c_test(test_collision SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_collision.c LABELS physics TIMEOUT 120)
dl_add_c_test(test_tangential SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_tangential.c LABELS physics TIMEOUT 120)
dl_add_c_test(test_energy SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_energy.c LABELS physics TIMEOUT 120)
dl_add_c_test(test_slip SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_slip.c LABELS physics TIMEOUT 300)
if(TARGET dilato-energy)
  dl_add_c_test(test_budget SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_budget.c
    ARGS $<TARGET_FILE:dilato-energy> LABELS physics TIMEOUT 120)
  add_dependencies(test_budget dilato-energy)
else()
  dl_add_c_test(test_budget SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_budget.c LABELS physics TIMEOUT 120)
endif()
dl_add_c_test(test_walls SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_walls.c ARGS main LABELS physics TIMEOUT 120)
add_test(NAME test_walls.initial_force COMMAND test_walls initial_force WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(test_walls.initial_force PROPERTIES TIMEOUT 60 LABELS physics)
dl_add_c_test(test_dilation SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_dilation.c LABELS physics TIMEOUT 60)
dl_add_c_test(test_determinism SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_determinism.c LABELS physics TIMEOUT 120)
dl_add_c_test(test_deposition SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_deposition.c LABELS "physics;slow" TIMEOUT 300)
# The compiled library holds no fused multiply-add (bits independent of the build).
add_test(NAME no_fma COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/no_fma.sh $<TARGET_FILE:dilato>)
set_tests_properties(no_fma PROPERTIES LABELS physics TIMEOUT 60)
dl_add_c_test(test_mobilisation SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_mobilisation.c LABELS physics TIMEOUT 60)
