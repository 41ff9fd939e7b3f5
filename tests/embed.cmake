# Install and embed (README.md, "Installing and linking"): an outside project built
# against the installed tree (find_package and pkg-config), and one that includes the
# source tree with add_subdirectory; each runs a 60-grain scene through the public API.
add_test(NAME embed_install
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/embed.sh install ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/embed-install)
add_test(NAME embed_subdirectory
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/embed.sh subdirectory ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/embed-subdirectory)
set_tests_properties(embed_install embed_subdirectory PROPERTIES LABELS embed TIMEOUT 300
  SKIP_RETURN_CODE 77 ENVIRONMENT "OMP_WAIT_POLICY=passive;DILATO_SANITIZED=${DILATO_SANITIZE};DL_VERSION=${PROJECT_VERSION};DL_SOVERSION=${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}")
