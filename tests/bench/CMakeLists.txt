# Google Benchmark programs, one executable per topic (<topic>_bench.cpp).
find_package(benchmark REQUIRED)

# Vehicle model: ns per step and real-time factor.
add_executable(model_bench model_bench.cpp)
target_link_libraries(model_bench PRIVATE hilemu::manoeuvres benchmark::benchmark)
target_compile_definitions(model_bench PRIVATE HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Loop timing: the realtime layer's per-tick cost in virtual time (Google Benchmark), and
# `loop_latency_bench latency ...`, the native 1 kHz wake-up latency run that tools/bench-latency
# compares with cyclictest.
add_executable(loop_latency_bench loop_latency_bench.cpp)
target_link_libraries(loop_latency_bench PRIVATE hilemu::realtime benchmark::benchmark CLI11::CLI11)
