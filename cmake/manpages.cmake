# manpages.cmake — section-1 man pages made from each program's --help at build time, with
# help2man (Debian package help2man), installed under share/man/man1. The version comes from
# the project (--version-string), so a program is not required to have --version for its
# page to be made; a program whose --help fails gets a stub page (cmake/manpage.cmake).
# Without help2man the pages are skipped, with a message.
# Expects DL_PROGRAMS (target names) from CMakeLists.txt.
find_program(DILATO_HELP2MAN help2man)
if(NOT DILATO_HELP2MAN)
  message(STATUS "help2man: not found (no man pages; Debian package help2man)")
  return()
endif()
set(DL_MAN_DIR ${CMAKE_CURRENT_BINARY_DIR}/man/man1)
file(MAKE_DIRECTORY ${DL_MAN_DIR})
set(DL_MAN_PAGES)
# the NAME line of each page
set(DL_MAN_dilato "simulate a 2D granular column under thermal cycling")
set(DL_MAN_run "run a scene, resuming from its checkpoints")
set(DL_MAN_resume "continue a run from a named checkpoint")
set(DL_MAN_inspect "print and verify a checkpoint")
set(DL_MAN_diff "compare two checkpoints bit for bit")
set(DL_MAN_check "validate scene files")
set(DL_MAN_sweep "parameter sweeps and campaign plans, run here or as a Slurm job array")
set(DL_MAN_status "show where a run is, also while it runs")
set(DL_MAN_export "write series frames as a LAMMPS dump, extended XYZ, 3-D H5MD, or the contact network as VTK lines or LAMMPS bonds")
set(DL_MAN_mobilisation "friction mobilised per height over cycles of a branch")
set(DL_MAN_movie "draw a snapshot series as PNG frames or an MP4 or GIF movie")
foreach(t ${DL_PROGRAMS})
  get_target_property(name ${t} OUTPUT_NAME)
  if(NOT name)
    set(name ${t})
  endif()
  set(page ${DL_MAN_DIR}/${name}.1)
  if(DEFINED DL_MAN_${name})
    set(what "${DL_MAN_${name}}")
  else()
    string(REPLACE "dilato-" "" what ${name})
    set(what "${what} analysis of dilato snapshot series")
  endif()
  add_custom_command(OUTPUT ${page}
    COMMAND ${CMAKE_COMMAND} -DHELP2MAN=${DILATO_HELP2MAN} -DPROG=$<TARGET_FILE:${t}>
            -DPAGE=${page} -DNAME=${name} -DWHAT=${what} -DVERSION=${PROJECT_VERSION}
            -P ${CMAKE_CURRENT_LIST_DIR}/manpage.cmake
    DEPENDS ${t} ${CMAKE_CURRENT_LIST_DIR}/manpage.cmake
    COMMENT "man page ${name}.1 (help2man)" VERBATIM)
  list(APPEND DL_MAN_PAGES ${page})
endforeach()
# `man dilato-run` etc.: one page per sub-command, from `dilato CMD --help`
if(TARGET dilato_cli)
  foreach(cmd run resume inspect diff check sweep status export mobilisation movie)
    set(page ${DL_MAN_DIR}/dilato-${cmd}.1)
    add_custom_command(OUTPUT ${page}
      COMMAND ${CMAKE_COMMAND} -DHELP2MAN=${DILATO_HELP2MAN} -DPROG=$<TARGET_FILE:dilato_cli>
              -DPAGE=${page} -DNAME=dilato-${cmd} -DWHAT=${DL_MAN_${cmd}}
              -DVERSION=${PROJECT_VERSION} -DCMD=${cmd} -P ${CMAKE_CURRENT_LIST_DIR}/manpage.cmake
      DEPENDS dilato_cli ${CMAKE_CURRENT_LIST_DIR}/manpage.cmake
      COMMENT "man page dilato-${cmd}.1 (help2man)" VERBATIM)
    list(APPEND DL_MAN_PAGES ${page})
  endforeach()
endif()
add_custom_target(dilato_man ALL DEPENDS ${DL_MAN_PAGES})
install(FILES ${DL_MAN_PAGES} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
