# Google Benchmark programs, one executable per topic (<topic>_bench.cpp).
find_package(benchmark REQUIRED)

# Loop timing: the realtime layer's per-tick cost in virtual time (Google Benchmark), and
# `loop_latency_bench latency ...`, the native 1 kHz wake-up latency run that tools/bench-latency
# compares with cyclictest.
add_executable(loop_latency_bench loop_latency_bench.cpp)
target_link_libraries(loop_latency_bench PRIVATE hilemu::realtime benchmark::benchmark CLI11::CLI11)
