# Sweeps and regression sets (docs/sweeps.md): a sweep file expanded into cases, one case run in
# process, a local pool of case processes, the merged report. On top of the emulator (scenarios)
# and hil (replay --check); nothing below includes it.
add_library(hilemu_sweep
  number_text.cpp
  sweep_file.cpp
  vehicle_override.cpp
  plan.cpp
  case_runner.cpp
  local_pool.cpp
  svg_plot.cpp
  report.cpp
  slurm_job.cpp
  slurm_submit.cpp)
add_library(hilemu::sweep ALIAS hilemu_sweep)
target_link_libraries(hilemu_sweep PUBLIC hilemu::compile_options hilemu::common hilemu::manoeuvres hilemu::hil
                                   PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
# GCC 12's -Wrestrict misfires on `"text" + std::to_string(n)` (GCC bug 105329); the reports are built
# from such pieces throughout.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(hilemu_sweep PRIVATE -Wno-restrict)
endif()
