# The series as outside readers see it (docs/series.md): the layout (UTF-8, units, box,
# slice edges), series written by 0.1.0, reading a running run's series. The checks
# with Debian's h5py and MDAnalysis are in tests/outside_readers.sh (tests/export.cmake).
dl_add_c_test(test_series_compat SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_series_compat.c
  LIBS dilato_series LABELS series)
