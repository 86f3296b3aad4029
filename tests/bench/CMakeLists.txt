# Google Benchmark programs (<topic>_bench.cpp, one executable each). Run them all with tools/bench.
find_package(benchmark REQUIRED)

add_executable(dbc_bench dbc_bench.cpp)
target_compile_definitions(dbc_bench PRIVATE HILEMU_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
target_link_libraries(dbc_bench PRIVATE hilemu::dbc hilemu::compile_options benchmark::benchmark)
