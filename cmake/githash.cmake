# githash.cmake — write OUT with the commit the sources are at, at build time (not at
# configure time: a build folder configured once and rebuilt later must not report the
# old commit). Rewrites OUT only when the text changes, so nothing recompiles otherwise.
#   cmake -DSRC=<source dir> -DOUT=<header> -P githash.cmake
# Outside a checkout, cmake/commit.txt (filled in by git archive) gives the commit.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${SRC}
  OUTPUT_VARIABLE h OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT h)
  # not a checkout: a `git archive` of one (the campaign's build, a source tarball) has the
  # commit in cmake/commit.txt (export-subst in .gitattributes)
  set(h "unknown")
  if(EXISTS ${SRC}/cmake/commit.txt)
    file(READ ${SRC}/cmake/commit.txt c)
    string(STRIP "${c}" c)
    if(c MATCHES "^[0-9a-f]+$")
      string(SUBSTRING "${c}" 0 12 h)
    endif()
  endif()
else()
  # tracked files changed since that commit: say so
  execute_process(COMMAND git status --porcelain --untracked-files=no WORKING_DIRECTORY ${SRC}
    OUTPUT_VARIABLE dirty OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(dirty)
    set(h "${h}-dirty")
  endif()
endif()
set(text "#define DILATO_GIT_HASH \"${h}\"\n")
set(old "")
if(EXISTS ${OUT})
  file(READ ${OUT} old)
endif()
if(NOT old STREQUAL text)
  file(WRITE ${OUT} "${text}")
endif()
