# Every relative link and cited path in docs/, models/ and the sources' comments exists
# (cited_paths.py); the checker's own self-test shows it finds each kind of broken citation.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME docs.cited_paths_exist
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/cited_paths.py ${PROJECT_SOURCE_DIR})
add_test(NAME docs.cited_paths_self_test
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/cited_paths.py --self-test)
set_tests_properties(docs.cited_paths_exist docs.cited_paths_self_test PROPERTIES LABELS docs TIMEOUT 60)
