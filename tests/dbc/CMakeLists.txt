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
