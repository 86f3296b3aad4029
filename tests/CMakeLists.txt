# Test suite. Labels: `unit` (always), `corpus` (reads ../shared; skips when absent),
# `vcan` (needs a kernel with SocketCAN vcan; tools/test runs these through tools/vcan-vm).
include(GoogleTest)
add_subdirectory(dbc)
if(HILEMU_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
