add_executable(emulator_tests
  tire_model_test.cpp
  parameter_loader_test.cpp
  two_track_model_test.cpp
  bicycle_and_linearization_test.cpp
  powertrain_test.cpp
  steering_test.cpp
  allocation_test.cpp
  test_support.cpp)
target_link_libraries(emulator_tests PRIVATE hilemu::emulator GTest::gtest_main)
target_compile_definitions(emulator_tests PRIVATE HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(emulator_tests PROPERTIES LABELS unit)
