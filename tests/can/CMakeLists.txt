# Tests of the CAN vocabulary: frames, the candump text forms, the frame-log seam. No kernel needed.
add_executable(can_tests
  asc_log_test.cpp
  blf_log_test.cpp
  candump_format_test.cpp
  frame_log_test.cpp
  interface_name_test.cpp
  time_ordered_frames_test.cpp)
target_compile_definitions(can_tests PRIVATE HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
find_package(ZLIB REQUIRED)
target_link_libraries(can_tests PRIVATE hilemu::can hilemu::test_support GTest::gtest_main ZLIB::ZLIB)
gtest_discover_tests(can_tests PROPERTIES LABELS unit)

# Independent readers agree with hilemu's ASC and BLF frame for frame, and hilemu reads what python-can
# writes (issue 13): python3-can 4.1, tshark and can-utils' asc2log from Debian (tools/setup installs them).
find_program(HILEMU_SYSTEM_PYTHON_FOR_LOGS python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
add_test(NAME vector_logs_agree_with_python_can_tshark_and_asc2log
         COMMAND ${HILEMU_SYSTEM_PYTHON_FOR_LOGS} ${CMAKE_CURRENT_SOURCE_DIR}/vector_interop_test.py $<TARGET_FILE:hilemu>
                 ${PROJECT_SOURCE_DIR}/tests ${CMAKE_CURRENT_BINARY_DIR}/vector_interop)
set_tests_properties(vector_logs_agree_with_python_can_tshark_and_asc2log PROPERTIES LABELS interop TIMEOUT 300)
