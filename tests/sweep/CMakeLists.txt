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
