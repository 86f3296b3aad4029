# can_io tests. `unit`: no kernel needed. `vcan`: need a SocketCAN kernel with vcan; tools/test runs
# them through tools/vcan-vm (they fail with a clear message elsewhere).
add_executable(can_io_unit_tests
  bus_event_log_test.cpp
  error_frame_test.cpp
  id_filter_test.cpp
  kernel_frame_test.cpp
  link_monitor_test.cpp)
target_link_libraries(can_io_unit_tests PRIVATE hilemu::can_io GTest::gmock GTest::gtest_main)
gtest_discover_tests(can_io_unit_tests PROPERTIES LABELS unit)


if(HILEMU_BUILD_VCAN_TESTS)  # the vcan tests down to endif() (top-level CMakeLists.txt)
add_executable(can_io_vcan_tests
  socketcan_bus_backpressure_test.cpp
  socketcan_bus_interop_test.cpp
  socketcan_bus_link_test.cpp
  vcan_support.cpp)
target_link_libraries(can_io_vcan_tests PRIVATE hilemu::can_io hilemu::test_support fmt::fmt GTest::gtest_main
                      Threads::Threads)
target_compile_definitions(can_io_vcan_tests PRIVATE
  HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HILEMU_SYSTEM_PYTHON="${HILEMU_SYSTEM_PYTHON}")
# A generous per-test limit: under qemu's TCG on a loaded machine a python-can start alone takes ~20 s.
gtest_discover_tests(can_io_vcan_tests PROPERTIES LABELS vcan TIMEOUT 300)
endif()
