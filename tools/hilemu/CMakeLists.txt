# The `hilemu` program: the one place where the layers are wired together.
add_executable(hilemu
  main.cpp
  dbc_command.cpp
  scenario_command.cpp
  scenario_output.cpp
  name_suggestions.cpp
  linearize_command.cpp
  run_command.cpp
  replay_command.cpp)
target_compile_definitions(hilemu PRIVATE HILEMU_VERSION="${PROJECT_VERSION}")
target_link_libraries(hilemu PRIVATE hilemu::compile_options hilemu::dbc hilemu::can_io hilemu::manoeuvres
                                     CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
