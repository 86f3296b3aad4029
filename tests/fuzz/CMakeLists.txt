# libFuzzer targets (clang only; preset `fuzz`, HILEMU_BUILD_FUZZERS=ON). Run them with tools/fuzz.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "HILEMU_BUILD_FUZZERS needs clang (cmake --preset fuzz)")
endif()

find_package(ZLIB REQUIRED)  # blf_log_fuzzer wraps its input in zlib containers

function(hilemu_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE hilemu::compile_options ${ARGN})
endfunction()

hilemu_fuzzer(dbc_parser_fuzzer hilemu::dbc)
hilemu_fuzzer(dbc_decode_fuzzer hilemu::dbc)
hilemu_fuzzer(candump_line_fuzzer hilemu::can)
hilemu_fuzzer(frame_log_fuzzer hilemu::can)
hilemu_fuzzer(asc_log_fuzzer hilemu::can)
hilemu_fuzzer(blf_log_fuzzer hilemu::can ZLIB::ZLIB)
hilemu_fuzzer(mapping_fuzzer hilemu::hil)
hilemu_fuzzer(preset_fuzzer hilemu::hil fmt::fmt)
hilemu_fuzzer(recording_config_fuzzer hilemu::hil)
hilemu_fuzzer(ticks_log_fuzzer hilemu::hil)
hilemu_fuzzer(replay_tick_fuzzer hilemu::hil)
hilemu_fuzzer(road_fuzzer hilemu::emulator)
hilemu_fuzzer(tir_fuzzer hilemu::emulator)
hilemu_fuzzer(input_csv_fuzzer hilemu::hil)
