# manpages.cmake — section-1 man pages made from each program's --help at build time, with
# help2man (Debian package help2man), installed under share/man/man1. The version comes from
# the project (--version-string), so a program is not required to have --version for its
# page to be made. Without help2man the pages are skipped, with a message.
# Expects DL_PROGRAMS (target names) from CMakeLists.txt.
find_program(DILATO_HELP2MAN help2man)
if(NOT DILATO_HELP2MAN)
  message(STATUS "help2man: not found (no man pages; Debian package help2man)")
  return()
endif()
set(DL_MAN_DIR ${CMAKE_CURRENT_BINARY_DIR}/man/man1)
file(MAKE_DIRECTORY ${DL_MAN_DIR})
set(DL_MAN_PAGES)
foreach(t ${DL_PROGRAMS})
  get_target_property(name ${t} OUTPUT_NAME)
  if(NOT name)
    set(name ${t})
  endif()
  set(page ${DL_MAN_DIR}/${name}.1)
  add_custom_command(OUTPUT ${page}
    COMMAND ${DILATO_HELP2MAN} --no-info --no-discard-stderr
            --version-string=${PROJECT_VERSION} --name=${name} --section=1
            --source=dilato --manual=dilato --output=${page} $<TARGET_FILE:${t}>
    DEPENDS ${t}
    COMMENT "man page ${name}.1 (help2man)")
  list(APPEND DL_MAN_PAGES ${page})
endforeach()
add_custom_target(dilato_man ALL DEPENDS ${DL_MAN_PAGES})
install(FILES ${DL_MAN_PAGES} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
