# The application core: signal mapping, end-to-end protection, the deterministic session, and the
# live runner that drives it on SocketCAN. A library so that tests, benchmarks and the replay reuse
# exactly the code `hilemu run` runs.
add_library(hilemu_app STATIC
  e2e_protection.cpp
  input_monitor.cpp
  live_runner.cpp
  mapping_file.cpp
  model_inputs.cpp
  name_suggestions.cpp
  notice.cpp
  notice_log.cpp
  output_scheduler.cpp
  output_comparison.cpp
  output_source.cpp
  recorder.cpp
  recording.cpp
  replay.cpp
  replay_input.cpp
  session.cpp
  session_setup.cpp
  sha256.cpp
  status_frame.cpp
  timing_window.cpp
  unit_conversion.cpp)
add_library(hilemu::app ALIAS hilemu_app)
target_link_libraries(hilemu_app
  PUBLIC hilemu::compile_options hilemu::dbc hilemu::can_io hilemu::realtime hilemu::emulator spdlog::spdlog
  PRIVATE fmt::fmt tomlplusplus::tomlplusplus Boost::headers Threads::Threads OpenSSL::Crypto)
# The build's identity goes into every recording (config.toml); git describe as of configure time.
execute_process(COMMAND git describe --always --dirty --tags WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE HILEMU_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT HILEMU_GIT_DESCRIBE)
  set(HILEMU_GIT_DESCRIBE "unknown")
endif()
target_compile_definitions(hilemu_app PRIVATE HILEMU_VERSION="${PROJECT_VERSION}"
  HILEMU_GIT_DESCRIBE="${HILEMU_GIT_DESCRIBE}" HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The `hilemu` program: the one place where the layers are wired together.
add_executable(hilemu
  main.cpp
  dbc_command.cpp
  scenario_command.cpp
  scenario_output.cpp
  linearize_command.cpp
  run_command.cpp
  replay_command.cpp)
target_compile_definitions(hilemu PRIVATE HILEMU_VERSION="${PROJECT_VERSION}"
  HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(hilemu PRIVATE hilemu::compile_options hilemu::app hilemu::dbc hilemu::can_io hilemu::manoeuvres
                                     CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)

install(FILES ${PROJECT_SOURCE_DIR}/dbc/hilemu_vehicle.dbc ${PROJECT_SOURCE_DIR}/dbc/hilemu_vehicle.mapping.toml
        DESTINATION share/hilemu/dbc)
