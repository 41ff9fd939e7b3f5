# `dilato movie` and its raster module (src/analysis/raster.c, movie.c; docs/movie.md).
if(TARGET dilato_analysis)
  # PNG round trip through a reader written from the standard, disk and line coverage
  # against their areas, the colour map's lightness order, the font, a frame's layout
  dl_add_c_test(test_raster SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_raster.c
    LIBS dilato_analysis LABELS "analysis;movie" TIMEOUT 60)
endif()
