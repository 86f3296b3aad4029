# Google Benchmark programs (<topic>_bench.cpp, one executable each). Run them all with tools/bench.
find_package(benchmark REQUIRED)

# DBC: load time, decode and encode throughput on real databases.
add_executable(dbc_bench dbc_bench.cpp)
target_compile_definitions(dbc_bench PRIVATE HILEMU_SHARED_DIR="${HILEMU_SHARED_DIR}")
target_link_libraries(dbc_bench PRIVATE hilemu::dbc hilemu::compile_options benchmark::benchmark)

# Vehicle model: ns per step and real-time factor.
add_executable(model_bench model_bench.cpp)
target_link_libraries(model_bench PRIVATE hilemu::manoeuvres benchmark::benchmark)
target_compile_definitions(model_bench PRIVATE HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Loop timing: the realtime layer's per-tick cost in virtual time (Google Benchmark), and
# `loop_latency_bench latency ...`, the native 1 kHz wake-up latency run that tools/bench-latency
# compares with cyclictest.
add_executable(loop_latency_bench loop_latency_bench.cpp)
target_link_libraries(loop_latency_bench PRIVATE hilemu::realtime benchmark::benchmark CLI11::CLI11)

# The application core: per-tick cost of the deterministic session, and `session_bench latency`,
# the end-to-end latency through the live loop on an in-process bus (docs/realtime.md).
add_executable(session_bench session_bench.cpp ${PROJECT_SOURCE_DIR}/tests/hilemu/core_support.cpp)
target_link_libraries(session_bench PRIVATE hilemu::hil benchmark::benchmark CLI11::CLI11 Boost::headers Threads::Threads)
target_compile_definitions(session_bench PRIVATE HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Replay speed: the shipped 60 s drive at 1 ms steps, as real-time factor (goal >= 500x).
add_executable(replay_bench replay_bench.cpp)
target_link_libraries(replay_bench PRIVATE hilemu::hil benchmark::benchmark)
target_compile_definitions(replay_bench PRIVATE HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Frame logs: frames/s read, written and converted per format (candump, Vector ASC and BLF), docs/logs.md.
add_executable(frame_log_bench frame_log_bench.cpp)
target_link_libraries(frame_log_bench PRIVATE hilemu::can benchmark::benchmark)
target_compile_definitions(frame_log_bench PRIVATE HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Vehicle model numerics: a digest of long offline runs, to check a restructuring is bit-identical.
add_executable(model_digest model_digest.cpp)
target_link_libraries(model_digest PRIVATE hilemu::emulator)
target_compile_definitions(model_digest PRIVATE HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The same digests with glibc's libm variants for CPUs without FMA and AVX2: the model computes its
# sin, atan, exp ... itself (emulator/portable_math.hpp), so a run does not depend on the CPU's libm
# path. With std::sin and co. every digest differed.
add_test(NAME model_digest_is_the_same_with_glibcs_libm_variants_for_cpus_without_fma
         COMMAND sh -c "with=$($<TARGET_FILE:model_digest>) && without=$(GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA,-FMA4,-AVX $<TARGET_FILE:model_digest>) && echo \"$with\" && [ -n \"$with\" ] && [ \"$with\" = \"$without\" ]")
set_tests_properties(model_digest_is_the_same_with_glibcs_libm_variants_for_cpus_without_fma PROPERTIES LABELS unit TIMEOUT 120)
