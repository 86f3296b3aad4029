# Tests of the common helpers.
add_executable(common_tests
  name_suggestion_test.cpp)
target_link_libraries(common_tests PRIVATE hilemu::common GTest::gtest_main)
gtest_discover_tests(common_tests PROPERTIES LABELS unit)
