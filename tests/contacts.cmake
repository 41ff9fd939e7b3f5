# The contact network of the series (output.contacts; src/contacts.c, /contacts of
# src/series.c, docs/series.md "Contacts"): the force balance per grain, the run loop
# (threads, resume, the option off), the series layer (round trip, reopen, refusals).
dl_add_c_test(test_contacts SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_contacts.c LABELS "series;physics"
  TIMEOUT 120)
# Its exports: `dilato export --format vtk` read by ParaView's pvbatch, `--format
# lammps-data` by LAMMPS (`lmp`); each reader's part skipped, with a message, without it.
add_test(NAME export_contacts
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/export_contacts.sh $<TARGET_FILE:dilato_cli>
          ${CMAKE_CURRENT_BINARY_DIR}/export-contacts)
set_tests_properties(export_contacts PROPERTIES LABELS "series;export" TIMEOUT 300
  ENVIRONMENT "DILATO_SOURCE_DIR=${PROJECT_SOURCE_DIR};OMP_WAIT_POLICY=passive")
