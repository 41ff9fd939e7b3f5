# Scene parser tests (owner: scene). Built from scene.c + status.c directly, so they do
# not wait for the rest of the library; one ctest entry per group of test_scene.c.
set(DL_SCENE_GROUPS defaults derived examples good fixtures unknown_key misspelled wrong_type
  range missing inconsistent dt_limit csv duplicates diff misc slip kt_scaling)
dl_add_c_test(test_scene
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_scene.c ${CMAKE_SOURCE_DIR}/src/scene.c
          ${CMAKE_SOURCE_DIR}/src/status.c
  LIBS dilato_flags PkgConfig::LIBCONFIG m
  ARGS defaults
  LABELS scene)
target_include_directories(test_scene PRIVATE ${CMAKE_SOURCE_DIR}/include)
list(REMOVE_ITEM DL_SCENE_GROUPS defaults)
foreach(group ${DL_SCENE_GROUPS})
  add_test(NAME test_scene.${group} COMMAND test_scene ${group}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(test_scene.${group} PROPERTIES TIMEOUT 60 LABELS scene
    ENVIRONMENT "DILATO_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endforeach()
