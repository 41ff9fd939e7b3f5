# Instruction-set paths of the hot kernels (src/isa.h): each gives the golden hash, and
# the default binary runs on an old x86-64 (Nehalem, under qemu-user) with the same bits.
foreach(isa x86-64 avx2 avx512)
  add_test(NAME isa_path.${isa}
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/isa_path.sh ${isa} $<TARGET_FILE:dilato_cli>
            $<TARGET_FILE:test_restart> $<TARGET_FILE:test_determinism>
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(isa_path.${isa} PROPERTIES LABELS "isa;physics" TIMEOUT 300
    SKIP_RETURN_CODE 77
    ENVIRONMENT "DILATO_SOURCE_DIR=${PROJECT_SOURCE_DIR};OMP_WAIT_POLICY=passive")
endforeach()
# the program itself, not the `dilato` launcher: qemu-user emulates the launcher but runs
# the program it execs natively (no binfmt here), which would report this CPU's path
add_test(NAME qemu_nehalem
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/qemu_nehalem.sh $<TARGET_FILE:dilato_main>
          ${CMAKE_CURRENT_BINARY_DIR}/qemu-nehalem)
set_tests_properties(qemu_nehalem PROPERTIES LABELS isa TIMEOUT 300 SKIP_RETURN_CODE 77
  ENVIRONMENT "OMP_WAIT_POLICY=passive;DILATO_SANITIZED=${DILATO_SANITIZE}")
# isa_path.* run test_determinism's 1-4-thread runs again: never at the same time as
# test_determinism itself (tests/physics.cmake, added after this file), or the two
# oversubscribe 2 cores four times over.
set_tests_properties(isa_path.x86-64 isa_path.avx2 isa_path.avx512 PROPERTIES
  RESOURCE_LOCK dl_determinism_threads)
function(dl__lock_determinism)
  if(TEST test_determinism)
    set_tests_properties(test_determinism PROPERTIES RESOURCE_LOCK dl_determinism_threads)
  endif()
endfunction()
cmake_language(DEFER CALL dl__lock_determinism)
