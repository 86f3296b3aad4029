# can_io tests. `unit`: no kernel needed. `vcan`: need a SocketCAN kernel with vcan; tools/test runs
# them through tools/vcan-vm (they fail with a clear message elsewhere).
add_executable(can_io_unit_tests
  error_frame_test.cpp
  id_filter_test.cpp
  kernel_frame_test.cpp
  link_monitor_test.cpp)
target_link_libraries(can_io_unit_tests PRIVATE hilemu::can_io GTest::gtest_main)
gtest_discover_tests(can_io_unit_tests PROPERTIES LABELS unit)
