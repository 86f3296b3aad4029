add_executable(emulator_tests
  tire_model_test.cpp
  tir_file_test.cpp
  magic_formula_6_test.cpp
  differential_test.cpp
  parameter_loader_test.cpp
  two_track_model_test.cpp
  standstill_test.cpp
  aerodynamics_test.cpp
  bicycle_and_linearization_test.cpp
  powertrain_test.cpp
  steering_test.cpp
  allocation_test.cpp
  road_test.cpp
  subnormal_test.cpp
  portable_math_test.cpp
  test_support.cpp)
target_link_libraries(emulator_tests PRIVATE hilemu::emulator hilemu::test_support GTest::gtest_main)
target_compile_definitions(emulator_tests PRIVATE HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(emulator_tests PROPERTIES LABELS unit)

# The CLI end to end: `hilemu linearize` prints the matrices, and a bad preset name fails with a message.
add_test(NAME hilemu_linearize_prints_matrices
         COMMAND hilemu linearize --vehicle bicycle_carsim --speed 16.7 --steer 1 --step 0.05)
set_tests_properties(hilemu_linearize_prints_matrices PROPERTIES LABELS unit
                     PASS_REGULAR_EXPRESSION "A \\(continuous\\) =.*B_d \\(zoh\\) =")
add_test(NAME hilemu_linearize_rejects_unknown_preset COMMAND hilemu linearize --vehicle no_such_car --speed 10)
set_tests_properties(hilemu_linearize_rejects_unknown_preset PROPERTIES LABELS unit WILL_FAIL TRUE)
