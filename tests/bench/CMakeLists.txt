find_package(benchmark REQUIRED)
add_executable(model_bench model_bench.cpp)
target_link_libraries(model_bench PRIVATE hilemu::emulator benchmark::benchmark)
target_compile_definitions(model_bench PRIVATE HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
