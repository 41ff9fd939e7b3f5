# The contact network of the series (output.contacts; src/contacts.c, /contacts of
# src/series.c, docs/series.md "Contacts"): the force balance per grain, the run loop
# (threads, resume, the option off), the series layer (round trip, reopen, refusals).
dl_add_c_test(test_contacts SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_contacts.c LABELS "series;physics"
  TIMEOUT 120)
