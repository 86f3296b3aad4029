# The `hilemu` program: the one place where the layers are wired together.
add_executable(hilemu
  main.cpp
  dbc_command.cpp
  scenario_command.cpp
  scenario_output.cpp
  linearize_command.cpp
  log_command.cpp
  run_command.cpp
  replay_command.cpp
  ctl_command.cpp
  sweep_command.cpp
  sweep_slurm_command.cpp)
target_compile_definitions(hilemu PRIVATE HILEMU_VERSION="${PROJECT_VERSION}"
  HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(hilemu PRIVATE hilemu::compile_options hilemu::common hilemu::hil hilemu::dbc hilemu::can_io hilemu::manoeuvres hilemu::sweep
                                     CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)

# What `cmake --install` and the Debian package (CPack, top-level CMakeLists.txt) hold: the program and
# its data, laid out as hil/data_directories.hpp looks for them (bin/hilemu -> share/hilemu/...).
file(GLOB shipped_mappings CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/dbc/*.mapping.toml")
file(GLOB shipped_presets CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/emulator/presets/*.toml")
install(TARGETS hilemu RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/dbc/hilemu_vehicle.dbc ${shipped_mappings} DESTINATION ${HILEMU_INSTALL_DATADIR}/dbc)
install(FILES ${shipped_presets} DESTINATION ${HILEMU_INSTALL_DATADIR}/presets)
file(GLOB shipped_roads CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/emulator/roads/*.toml")
install(FILES ${shipped_roads} DESTINATION ${HILEMU_INSTALL_DATADIR}/roads)
# .tir tire data next to the presets: a preset's tires.tir_file is looked up in ../tires (parameter_loader.cpp).
file(GLOB shipped_tires CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/emulator/tires/data/*.tir")
install(FILES ${shipped_tires} DESTINATION ${HILEMU_INSTALL_DATADIR}/tires)
file(GLOB shipped_fault_schedules CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/hil/faults/examples/*.toml")
install(FILES ${shipped_fault_schedules} DESTINATION ${HILEMU_INSTALL_DATADIR}/faults)
file(GLOB shipped_sweeps CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/sweep/examples/*.toml")
install(FILES ${shipped_sweeps} DESTINATION ${HILEMU_INSTALL_DATADIR}/sweeps)
file(GLOB shipped_documents CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/docs/*.md")
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${shipped_documents} DESTINATION ${CMAKE_INSTALL_DOCDIR})
