# Offline manoeuvres: metric computations on synthetic signals, the drivers, whole scenarios.
add_executable(manoeuvres_tests
  profile_test.cpp
  metrics_test.cpp
  speed_controller_test.cpp
  path_follower_test.cpp
  path_projection_test.cpp
  scenario_end_to_end_test.cpp
  traction_and_balance_test.cpp
  butterworth_filter_test.cpp
  fmvss126_test.cpp
  road_scenarios_test.cpp
  bicycle_friction_test.cpp
  inputs_run_test.cpp)
target_link_libraries(manoeuvres_tests PRIVATE hilemu::manoeuvres GTest::gtest_main)
hilemu_discover_tests(manoeuvres_tests FULL_SERIES Fmvss126.SineWithDwellSeriesRunsToTheEndWithAVerdict)
