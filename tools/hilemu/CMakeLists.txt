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
target_link_libraries(hilemu PRIVATE hilemu::compile_options hilemu::common hilemu::hil hilemu::dbc hilemu::can_io hilemu::manoeuvres
                                     CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)

install(FILES ${PROJECT_SOURCE_DIR}/dbc/hilemu_vehicle.dbc ${PROJECT_SOURCE_DIR}/dbc/hilemu_vehicle.mapping.toml
        ${PROJECT_SOURCE_DIR}/dbc/hilemu_vehicle_two_bus.mapping.toml
        DESTINATION share/hilemu/dbc)
