# The sweep layer (docs/sweeps.md). Label unit: offline, short scenarios (a few seconds in all).
add_executable(hilemu_sweep_tests sweep_file_test.cpp vehicle_override_test.cpp)
target_link_libraries(hilemu_sweep_tests PRIVATE hilemu::sweep GTest::gtest_main)
gtest_discover_tests(hilemu_sweep_tests PROPERTIES LABELS unit TIMEOUT 60)

# hilemu sweep as a user and a cluster run it (label unit, offline, about 7 s): the merged report
# byte-identical for --jobs 1, --jobs 2 and `case` called in reverse order; an interrupted run (SIGINT
# after two results) resumes without re-running the finished cases (same inode and mtime); missing
# cases listed with exit 1; another sweep file into the same directory refused; a bad file located; a
# one-at-a-time study's change table and tornado chart (a higher CG rolls more, and tops the chart).
add_test(NAME hilemu_sweep_report_is_identical_whatever_ran_the_cases_and_an_interrupted_run_resumes
         COMMAND ${HILEMU_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/sweep_cli_test.py $<TARGET_FILE:hilemu>)
set_tests_properties(hilemu_sweep_report_is_identical_whatever_ran_the_cases_and_an_interrupted_run_resumes
                     PROPERTIES LABELS unit TIMEOUT 120)

# Regression sets (label unit): two recordings made in process (no kernel CAN), replayed as a sweep.
add_executable(hilemu_regression_set_tests regression_set_test.cpp ../hilemu/replay_support.cpp
                                           ../hilemu/core_support.cpp)
target_link_libraries(hilemu_regression_set_tests PRIVATE hilemu::hil hilemu::test_support GTest::gtest_main
                                                          Threads::Threads nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(hilemu_regression_set_tests PRIVATE HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                               HILEMU_EXECUTABLE="$<TARGET_FILE:hilemu>")
add_dependencies(hilemu_regression_set_tests hilemu)
gtest_discover_tests(hilemu_regression_set_tests PROPERTIES LABELS unit TIMEOUT 120)
