# Tests of the DBC library.

# Hand-written tests of the grammar, the diagnostics and the codec (no external files). The
# allocation counter (hilemu::test_support) replaces global operator new in this binary to prove the
# per-frame paths allocate nothing.
add_executable(dbc_tests
  allocation_test.cpp
  bit_layout_test.cpp
  codec_test.cpp
  name_and_text_test.cpp
  overlap_check_test.cpp
  parser_diagnostics_test.cpp
  parser_grammar_test.cpp
  vector_details_test.cpp
  vehicle_database_test.cpp)
target_compile_definitions(dbc_tests PRIVATE HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(dbc_tests PRIVATE hilemu::dbc hilemu::compile_options hilemu::test_support GTest::gtest_main)
gtest_discover_tests(dbc_tests PROPERTIES LABELS unit)

# The real-world corpus and the reference vectors in ../shared (skipped when absent).
add_executable(dbc_corpus_tests
  allocation_test.cpp
  corpus_load_test.cpp
  dbc_vectors_test.cpp)
target_compile_definitions(dbc_corpus_tests PRIVATE
  HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HILEMU_SHARED_DIR="${HILEMU_SHARED_DIR}")
target_link_libraries(dbc_corpus_tests PRIVATE hilemu::dbc hilemu::compile_options hilemu::test_support
                      nlohmann_json::nlohmann_json GTest::gtest_main)
gtest_discover_tests(dbc_corpus_tests TEST_FILTER "-NoAllocation.*" PROPERTIES LABELS corpus)

# `hilemu dbc` on the hand-written files of Vector's details (issue 13): run as a user runs it, with the
# checks of tests/hilemu/expect_output.cmake.
set(details "${CMAKE_CURRENT_SOURCE_DIR}/data")
function(dbc_details_cli_test name)
  cmake_parse_arguments(PARSE_ARGV 1 test "" "" "ARGS;CHECKS")
  list(JOIN test_ARGS "|" command)
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:hilemu>|${command}" ${test_CHECKS}
                                -P ${PROJECT_SOURCE_DIR}/tests/hilemu/expect_output.cmake)
  set_tests_properties(${name} PROPERTIES LABELS unit)
endfunction()

# Before: 6 errors ("expected a DBC keyword ..., found '/'") and exit status 2.
dbc_details_cli_test(hilemu_dbc_info_accepts_line_comments_with_warnings
  ARGS dbc info ${details}/line_comments.dbc
  CHECKS "-DSTDOUT_REGEX=version   2.0\n  nodes     PANEL\n  1 messages, 2 signals.*0x200  DASH_STATUS  dlc 2"
         "-DSTDERR_REGEX=line_comments.dbc:2:15: warning: '//' comment is not DBC syntax.*line_comments.dbc:8:58: warning: '//' comment")
dbc_details_cli_test(hilemu_dbc_decode_with_line_comments
  ARGS dbc decode --quiet --single-line ${details}/line_comments.dbc ${details}/line_comments.log
  CHECKS "-DSTDOUT_REGEX=^\\(1700000000.000000\\) vcan0 200#C802 :: DASH_STATUS\\(Brightness: 100.0 %, Mode: 'Night'\\)\n$"
         -DEMPTY_STDERR=ON)
