# bench/movie.cmake — what a frame of `dilato movie` costs at 7500 grains (bench/movie_cost.c);
# never run by ctest (docs/movie.md and bench/README.md §5 quote its figures).
if(TARGET dilato_analysis AND TARGET dilato_cli)
  add_executable(bench_movie_cost ${CMAKE_CURRENT_LIST_DIR}/movie_cost.c)
  target_link_libraries(bench_movie_cost PRIVATE dilato_analysis dilato)
  set_target_properties(bench_movie_cost PROPERTIES OUTPUT_NAME movie_cost)
endif()
