# The asan preset is a unity build (CMAKE_UNITY_BUILD: each target's sources compiled up to 8 at a time
# as one file), which takes about 40 % less compile time: the headers and the templates the sources
# share are compiled once per batch instead of once per source (docs/testing.md). The test code is a
# unity build in every preset (tests/CMakeLists.txt). The release build of the libraries and tools is
# not: it stays the build users and the benchmarks get, and it keeps checking that every source
# includes what it uses.
#
# These sources name a file-local helper (in an anonymous namespace) as another source of their target
# does, which one translation unit cannot hold twice; they are compiled on their own. A new clash is a
# compile error of the asan build only ("redefinition of ... {anonymous}::NAME"): add the source here,
# or give the helper a name of its own.
function(hilemu_compile_alone directory)
  list(TRANSFORM ARGN PREPEND "${PROJECT_SOURCE_DIR}/${directory}/")
  set_source_files_properties(${ARGN} DIRECTORY "${PROJECT_SOURCE_DIR}/${directory}"
                              PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
endfunction()

if(CMAKE_UNITY_BUILD)
  hilemu_compile_alone(can blf_log.cpp candump_format.cpp candump_log.cpp)
  hilemu_compile_alone(can_io bus_event_log.cpp socketcan_bus.cpp)
  hilemu_compile_alone(emulator road_loader.cpp)
  hilemu_compile_alone(emulator/manoeuvres longitudinal_scenarios.cpp)
  # replay/input_csv.cpp: InputCsvSource::Pass (a type of its header's class) holds the file-local
  # Reader; outside its own translation unit GCC refuses that (-Wsubobject-linkage).
  hilemu_compile_alone(hil output_source.cpp replay/input_csv.cpp)
  hilemu_compile_alone(sweep report.cpp)
endif()
# The test code's clashes: a unity build in every preset.
hilemu_compile_alone(tests/dbc vector_details_test.cpp)
hilemu_compile_alone(tests/emulator magic_formula_6_test.cpp)
hilemu_compile_alone(tests/manoeuvres traction_and_balance_test.cpp)
hilemu_compile_alone(tests/hilemu session_test.cpp mapping_buses_test.cpp mapping_file_test.cpp model_fault_test.cpp
                     live_road_test.cpp live_scenario_test.cpp)
