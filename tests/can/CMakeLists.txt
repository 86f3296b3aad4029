# Tests of the CAN vocabulary: frames, the candump text forms, the frame-log seam. No kernel needed.
add_executable(can_tests
  candump_format_test.cpp)
target_link_libraries(can_tests PRIVATE hilemu::can GTest::gtest_main)
gtest_discover_tests(can_tests PROPERTIES LABELS unit)
