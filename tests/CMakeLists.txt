# Test suite. Labels: `unit` (the GoogleTest tests but `full_series`), `corpus` (reads
# HILEMU_SHARED_DIR, ../shared; skips when absent), `vcan` (needs a kernel with SocketCAN vcan;
# tools/test runs these through tools/vcan-vm), `vm` (boot tools/vcan-vm themselves; tools/test runs
# them on the host), `full_series` (hilemu_discover_tests below).
include(GoogleTest)

# gtest_discover_tests for TARGET with LABELS unit, except the tests named after FULL_SERIES, which get
# the label full_series instead (one label: CMake 3.25's gtest_discover_tests flattens a list). Each is
# a whole FMVSS 126 series checked once more in another way (15 to 46 s under ASan, some 45 s of the
# asan run's wall time on 2 jobs); tools/test runs them in the release build only. Under the sanitizers,
# the whole series still runs offline and live in LiveScenario.TheFmvss126Series* (both verdicts) and
# through the command in Fmvss126Command.SignalsSelectTheOutputColumnsOfEveryRunsCsv, and a live
# scenario's replay in LiveScenario.ARecordedLiveScenarioRun*. Optional TIMEOUT as gtest_discover_tests.
function(hilemu_discover_tests target)
  cmake_parse_arguments(PARSE_ARGV 1 discover "" "TIMEOUT" "FULL_SERIES")
  set(timeout "")
  if(discover_TIMEOUT)
    set(timeout TIMEOUT ${discover_TIMEOUT})
  endif()
  list(JOIN discover_FULL_SERIES ":" full_series)
  gtest_discover_tests(${target} TEST_FILTER "-${full_series}" PROPERTIES LABELS unit ${timeout})
  gtest_discover_tests(${target} TEST_FILTER "${full_series}" PROPERTIES LABELS full_series ${timeout})
endfunction()

# Debian's interpreter: it has python3-can and pytest (a `python3` earlier on PATH may not).
find_program(HILEMU_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)

# The shared real-world material (DBC corpus, reference vectors) beside the checkout; the `corpus` tests
# skip when it is absent. Point it elsewhere (or at a missing folder, to check the skips) at configure time.
set(HILEMU_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "The shared DBC corpus and vectors")

# The benchmarks are compiled as the release build is (they time it); then the test code is compiled at
# -O1 and as a unity build in every preset (cmake/hilemu_unity_build.cmake lists the sources compiled on
# their own): a clean release build takes some 2 minutes less, in CI too (docs/testing.md). The code
# under test keeps its preset's flags; -ffp-contract=off makes the bits the same at any -O.
if(HILEMU_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
set(CMAKE_UNITY_BUILD ON)
set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
add_compile_options(-O1)

add_subdirectory(support)
add_subdirectory(layers)

add_subdirectory(common)
add_subdirectory(can)
add_subdirectory(dbc)
add_subdirectory(can_io)
add_subdirectory(emulator)
add_subdirectory(manoeuvres)
add_subdirectory(realtime)
add_subdirectory(hilemu)
add_subdirectory(sweep)
add_subdirectory(tools)
if(HILEMU_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# The example pytest suite (examples/pytest, docs/testing_with_pytest.md; labels vcan and lock_step: tools/test runs it in
# tools/vcan-vm, whose VM has vcan0, beside the asan build): hilemu run in lock-step with the example ECU,
# the whole FMVSS 126 series with the example ESC (PASS, every ECU frame waited for, brake requests, no
# false alarm, JUnit, the recording replays with --check to zero differences), the same series without an
# ECU (FAIL: -rP prints both verdicts), and the fault tests. No cache or bytecode: the VM sees the checkout read-only.
if(HILEMU_BUILD_VCAN_TESTS)  # the vcan tests down to endif() (top-level CMakeLists.txt)
add_test(NAME example_pytest_suite_runs_hilemu_with_the_example_ecu_over_vcan
         COMMAND ${HILEMU_SYSTEM_PYTHON} -m pytest -v -rP -p no:cacheprovider ${PROJECT_SOURCE_DIR}/examples/pytest)
set_tests_properties(example_pytest_suite_runs_hilemu_with_the_example_ecu_over_vcan PROPERTIES LABELS "vcan;lock_step"
                     TIMEOUT 2400 ENVIRONMENT "HILEMU=$<TARGET_FILE:hilemu>;PYTHONDONTWRITEBYTECODE=1")
endif()
