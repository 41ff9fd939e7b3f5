# bench/contacts.cmake — what the contact network (output.contacts) costs in time and in
# series bytes (bench/contacts_cost.c); never run by ctest (docs/series.md, "Contacts",
# quotes its figures).
add_executable(bench_contacts_cost ${CMAKE_CURRENT_LIST_DIR}/contacts_cost.c)
target_include_directories(bench_contacts_cost PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(bench_contacts_cost PRIVATE dilato)
set_target_properties(bench_contacts_cost PROPERTIES OUTPUT_NAME contacts_cost)
