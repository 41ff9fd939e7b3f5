# Readers of dilato from outside its own C: a C++ program on the public headers.
# (The series readers — h5py, ASE, MDAnalysis, ParaView — are in export.cmake.)
if(TARGET dilato_shared)
  add_test(NAME cxx_headers
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cxx_headers.sh ${PROJECT_SOURCE_DIR}
            $<TARGET_FILE:dilato_shared> ${CMAKE_CURRENT_BINARY_DIR}/cxx-headers)
  set_tests_properties(cxx_headers PROPERTIES LABELS embed TIMEOUT 120 SKIP_RETURN_CODE 77
    ENVIRONMENT "DILATO_SANITIZED=${DILATO_SANITIZE}")
endif()
