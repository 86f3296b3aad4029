# The realtime layer: fixed-step loop on absolute deadlines, clocks (monotonic and virtual), timing
# statistics, real-time tuning. Standard library and POSIX only; knows nothing of CAN or vehicles.
add_library(hilemu_realtime
  clock.cpp
  histogram.cpp
  loop_statistics.cpp
  fixed_step_loop.cpp
  stop_flag.cpp
  tuning.cpp)
add_library(hilemu::realtime ALIAS hilemu_realtime)
target_link_libraries(hilemu_realtime PUBLIC hilemu::compile_options Threads::Threads)
