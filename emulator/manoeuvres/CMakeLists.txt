# Offline manoeuvres: drivers (speed PID, path follower), manoeuvre definitions, the runner and the
# metrics. Part of the emulator layer: simulated time only, no CAN, no clock.
add_library(hilemu_manoeuvres
  profile.cpp
  speed_controller.cpp
  path.cpp
  path_follower.cpp
  manoeuvre_driver.cpp
  runner.cpp
  anti_lock_brake.cpp
  steering_calibration.cpp
  metrics.cpp
  scenarios.cpp
  lateral_scenarios.cpp
  longitudinal_scenarios.cpp
  campaign_scenario.cpp
  butterworth_filter.cpp
  linear_handling.cpp
  stability_control.cpp
  fmvss126.cpp
  fmvss126_scenario.cpp
  road_scenarios.cpp
  inputs_run.cpp)
add_library(hilemu::manoeuvres ALIAS hilemu_manoeuvres)
target_link_libraries(hilemu_manoeuvres PUBLIC hilemu::emulator)
