# Snapshot series (src/series.c): round trip, layout, resume, refusals, XDMF sidecar.
# They link only dilato_series, so they build while the rest of the library is in work.
dl_add_c_test(test_series SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_series.c LIBS dilato_series
  LABELS series)
dl_add_c_test(test_series_errors SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_series_errors.c
  LIBS dilato_series LABELS series)
dl_add_c_test(test_series_xdmf SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_series_xdmf.c
  LIBS dilato_series LABELS series)

# Not a test: append timing, run by hand (tests/series/time_append N FRAMES).
add_executable(series_time_append ${CMAKE_CURRENT_SOURCE_DIR}/series/time_append.c)
target_link_libraries(series_time_append PRIVATE dilato_series)
