# `dilato export` and outside readers (docs/series.md): Debian's h5py reads a run's
# series, ASE and MDAnalysis the exports, ParaView's pvbatch the XDMF sidecar (skipped
# without h5py; each reader's part skipped, with a message, without it; .ci/run installs
# them).
add_test(NAME outside_readers
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/outside_readers.sh $<TARGET_FILE:dilato_cli>
          ${CMAKE_CURRENT_BINARY_DIR}/outside-readers)
set_tests_properties(outside_readers PROPERTIES LABELS "series;export" TIMEOUT 300
  SKIP_RETURN_CODE 77 ENVIRONMENT "DILATO_SOURCE_DIR=${PROJECT_SOURCE_DIR};OMP_WAIT_POLICY=passive")
# --frames: ranges inside the series, and refusals of ranges outside it
add_test(NAME export_frames
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/export_frames.sh $<TARGET_FILE:dilato_cli>
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/export-frames)
set_tests_properties(export_frames PROPERTIES LABELS "export;cli" TIMEOUT 60)
