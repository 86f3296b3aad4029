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

# The Slurm job array of a sweep (sweep/slurm_job.hpp, sweep/slurm_submit.hpp): the script's text and
# the submission against stand-in sbatch programs.
add_executable(sweep_slurm_tests slurm_job_test.cpp)
target_link_libraries(sweep_slurm_tests PRIVATE hilemu::sweep GTest::gtest_main)
gtest_discover_tests(sweep_slurm_tests PROPERTIES LABELS unit)

# `hilemu sweep slurm --submit` on a real single-node Slurm cluster (Debian's slurm-wlm and munge) that
# the test starts and stops itself (slurm_cluster.py), against `hilemu sweep run --jobs 2`: identical
# reports, the failed case listed and re-run alone. Label slurm: needs root; exit 77 (skipped) without
# root or the packages. About 20 s, most of it Slurm's scheduling and sbatch --wait's polling.
add_test(NAME sweep_slurm_job_array_reports_as_the_local_pool_and_reruns_the_failed_case
         COMMAND ${HILEMU_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/slurm_sweep_test.py $<TARGET_FILE:hilemu>)
set_tests_properties(sweep_slurm_job_array_reports_as_the_local_pool_and_reruns_the_failed_case PROPERTIES
                     LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 300 ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)
