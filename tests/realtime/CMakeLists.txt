add_executable(realtime_tests
  histogram_test.cpp
  fixed_step_loop_test.cpp
  loop_statistics_test.cpp
  stop_flag_test.cpp
  tuning_test.cpp)
target_link_libraries(realtime_tests PRIVATE hilemu::realtime GTest::gtest_main GTest::gmock)
# TIMEOUT: the signal test sleeps towards a one-hour deadline; it must be interrupted, never waited out.
gtest_discover_tests(realtime_tests PROPERTIES LABELS unit TIMEOUT 120)
