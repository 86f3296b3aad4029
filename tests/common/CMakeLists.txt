# Tests of the bottom library: the error base and the mapping of an exception to an exit status.
add_executable(common_tests error_test.cpp)
target_link_libraries(common_tests PRIVATE hilemu::common GTest::gtest_main)
gtest_discover_tests(common_tests PROPERTIES LABELS unit)
