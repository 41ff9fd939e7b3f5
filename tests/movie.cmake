# `dilato movie` and its raster module (src/analysis/raster.c, movie.c; docs/movie.md).
if(TARGET dilato_analysis)
  # PNG round trip through a reader written from the standard, disk and line coverage
  # against their areas, the colour map's lightness order, the font, a frame's layout
  dl_add_c_test(test_raster SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_raster.c
    LIBS dilato_analysis LABELS "analysis;movie" TIMEOUT 60)
endif()
if(TARGET dilato_cli)
  # `dilato movie` end to end on a series written by make_movie_series: a PNG without
  # ffmpeg (decoded by python3, the hot grain where it should be), MP4 and GIF checked by
  # ffprobe (skipped, with a message, without ffmpeg), refusals, a failing and a stopped
  # ffmpeg leaving no output and no partial file
  add_executable(make_movie_series ${CMAKE_CURRENT_SOURCE_DIR}/make_movie_series.c)
  target_link_libraries(make_movie_series PRIVATE dilato_series m)
  add_test(NAME movie
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/movie.sh $<TARGET_FILE:dilato_cli>
            $<TARGET_FILE:make_movie_series> ${CMAKE_CURRENT_BINARY_DIR}/movie)
  set_tests_properties(movie PROPERTIES LABELS "movie;cli" TIMEOUT 120)
endif()
