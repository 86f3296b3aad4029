# The `hilemu` command line, run as a user runs it.
add_executable(tools_tests scenario_command_test.cpp)
target_link_libraries(tools_tests PRIVATE hilemu::emulator GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(tools_tests PRIVATE HILEMU_EXECUTABLE="$<TARGET_FILE:hilemu>")
add_dependencies(tools_tests hilemu)
gtest_discover_tests(tools_tests PROPERTIES LABELS unit)
