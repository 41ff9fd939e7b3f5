# manpage.cmake — one man page from a program's help text, at build time (manpages.cmake).
#   cmake -DHELP2MAN=… -DPROG=<executable> -DPAGE=<out.1> -DNAME=<page name> -DWHAT=<one line>
#         -DVERSION=<x.y.z> [-DCMD=<dilato sub-command>] -P manpage.cmake
# With CMD the page is made from `PROG CMD --help` and renamed dilato-CMD (help2man names
# a page after the executable). The version comes from the project, so the program needs
# no --version. If help2man fails (a program whose --help misbehaves), the page says to
# run --help instead and the build goes on, with a warning.
# --locale=C.UTF-8: help2man's default locale C turned every non-ASCII character of the
# help text (ΔT_c, φ) into "??"; in C.UTF-8 (in every Debian libc) the page keeps its
# UTF-8, which man shows as is in a UTF-8 terminal and spells out (<Delta>) in others.
set(args --no-info --no-discard-stderr --version-string=${VERSION} "--name=${WHAT}" --section=1
    --source=dilato --manual=dilato --locale=C.UTF-8 --output=${PAGE})
if(CMD)
  list(APPEND args "--help-option=${CMD} --help")
endif()
execute_process(COMMAND ${HELP2MAN} ${args} ${PROG} RESULT_VARIABLE rc OUTPUT_QUIET
  ERROR_VARIABLE out)
string(TOUPPER "${NAME}" title)
if(NOT rc EQUAL 0)
  message(WARNING "help2man failed for ${NAME} (${out}); writing a stub page")
  string(REPLACE "-" "\\-" esc "${NAME}")
  file(WRITE ${PAGE} ".TH ${title} 1 \"\" \"dilato ${VERSION}\" \"dilato\"\n.SH NAME\n${esc} \\- ${WHAT}\n.SH DESCRIPTION\nRun \\fB${esc} \\-\\-help\\fR for the options.\n")
  return()
endif()
if(CMD)
  file(READ ${PAGE} text)
  string(REGEX REPLACE "\n\\.TH DILATO " "\n.TH ${title} " text "${text}")
  string(REGEX REPLACE "\ndilato \\\\- " "\n${NAME} \\\\- " text "${text}")
  file(WRITE ${PAGE} "${text}")
endif()
