# Tests of the common helpers: name suggestions, the error base and the exit status of an exception.
add_executable(common_tests
  error_test.cpp
  name_suggestion_test.cpp
  toml_key_depth_test.cpp)
target_link_libraries(common_tests PRIVATE hilemu::common GTest::gtest_main)
gtest_discover_tests(common_tests PROPERTIES LABELS unit)
