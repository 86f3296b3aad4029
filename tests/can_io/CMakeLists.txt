# Tests of the can_io layer.
add_executable(can_io_tests
  candump_format_test.cpp)
target_link_libraries(can_io_tests PRIVATE hilemu::can_io hilemu::compile_options GTest::gtest_main)
gtest_discover_tests(can_io_tests PROPERTIES LABELS unit)
