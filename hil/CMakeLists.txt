# The HIL core: everything between the bus and the vehicle model. The deterministic session (mapping,
# end-to-end protection, input monitor, output scheduler, status), the live runner that drives it on
# SocketCAN in real time (live/), and record and replay (replay/). A library so that the CLI, tests and
# benchmarks run exactly the same code. Layer rules inside it (tests/layers): the core files in hil/
# know no SocketCAN, no clock and no log format; live/ and replay/ build on the core.
add_library(hilemu_hil STATIC
  bus_interfaces.cpp
  control/command.cpp
  control/command_channel.cpp
  control/control_client.cpp
  control/control_endpoint.cpp
  data_directories.cpp
  e2e_protection.cpp
  faults/fault_builder.cpp
  faults/fault_json.cpp
  faults/fault_report.cpp
  faults/fault_schedule.cpp
  faults/fault_spec.cpp
  faults/fault_stage.cpp
  input_monitor.cpp
  mapping_file.cpp
  mapping/bus_section.cpp
  mapping/database_names.cpp
  mapping/description.cpp
  mapping/diagnostics.cpp
  mapping/e2e_rules.cpp
  mapping/input_messages.cpp
  mapping/input_signals.cpp
  mapping/message_entry.cpp
  mapping/model_section.cpp
  mapping/output_messages.cpp
  mapping/output_pages.cpp
  mapping/output_signals.cpp
  mapping/signal_values.cpp
  mapping/table_fields.cpp
  model_fault_report.cpp
  junit_report.cpp
  scenario_report.cpp
  model_inputs.cpp
  name_suggestions.cpp
  notice.cpp
  output_scheduler.cpp
  output_source.cpp
  background_task.cpp
  session.cpp
  session_setup.cpp
  status_frame.cpp
  summary.cpp
  unit_conversion.cpp
  live/live_run.cpp
  live/live_runner.cpp
  live/lock_step_gate.cpp
  live/notice_log.cpp
  live/run_summary.cpp
  live/socketcan_ports.cpp
  live/timing_window.cpp
  replay/output_comparison.cpp
  replay/control_log.cpp
  replay/recorder.cpp
  replay/recording.cpp
  replay/replay.cpp
  replay/input_csv.cpp
  replay/input_log.cpp
  replay/replay_input.cpp
  replay/replay_run.cpp
  replay/sha256.cpp)
add_library(hilemu::hil ALIAS hilemu_hil)
target_link_libraries(hilemu_hil
  PUBLIC hilemu::compile_options hilemu::common hilemu::can hilemu::dbc hilemu::can_io hilemu::realtime hilemu::emulator hilemu::manoeuvres spdlog::spdlog
  PRIVATE fmt::fmt nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus Boost::headers Threads::Threads OpenSSL::Crypto)
# The build's identity goes into every recording (config.toml); git describe as of configure time.
execute_process(COMMAND git describe --always --dirty --tags WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE HILEMU_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT HILEMU_GIT_DESCRIBE)
  set(HILEMU_GIT_DESCRIBE "unknown")
endif()
# Where data_directories.cpp looks for the shipped data: relative to the executable, as installed
# (bin/ -> share/hilemu), relative to the build tree's top (-> the source tree), and the configure-time
# source tree as the last resort.
file(RELATIVE_PATH data_from_binary_dir "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}"
     "${CMAKE_INSTALL_PREFIX}/${HILEMU_INSTALL_DATADIR}")
file(RELATIVE_PATH source_from_build_dir "${CMAKE_BINARY_DIR}" "${PROJECT_SOURCE_DIR}")
target_compile_definitions(hilemu_hil PRIVATE HILEMU_VERSION="${PROJECT_VERSION}"
  HILEMU_GIT_DESCRIBE="${HILEMU_GIT_DESCRIBE}" HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HILEMU_DATA_DIR_FROM_BINARY_DIR="${data_from_binary_dir}" HILEMU_SOURCE_DIR_FROM_BUILD_DIR="${source_from_build_dir}")
