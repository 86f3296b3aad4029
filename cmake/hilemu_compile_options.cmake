# Compile options shared by every target of the project.
#
# Determinism comes first: replay tests demand byte-identical output for identical input, so the
# compiler must not re-associate or fuse floating-point operations (-ffp-contract=off, and none of
# the value-unsafe math options) and we do not tune for the build machine's CPU (no -march=native).

add_library(hilemu_compile_options INTERFACE)
add_library(hilemu::compile_options ALIAS hilemu_compile_options)

target_compile_options(hilemu_compile_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  -ffp-contract=off
  -fno-math-errno)
target_include_directories(hilemu_compile_options INTERFACE ${PROJECT_SOURCE_DIR})
if(HILEMU_WERROR)
  target_compile_options(hilemu_compile_options INTERFACE -Werror)
endif()

if(HILEMU_SANITIZERS)
  add_compile_options(-fsanitize=${HILEMU_SANITIZERS} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${HILEMU_SANITIZERS})
endif()

# Fuzzing: coverage instrumentation for every library the fuzz targets link (tests/fuzz adds
# -fsanitize=fuzzer, with libFuzzer's main, to the targets themselves).
if(HILEMU_BUILD_FUZZERS)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
