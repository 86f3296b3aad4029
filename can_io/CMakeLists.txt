# The can_io layer: SocketCAN transport and the candump/cansend text formats. Knows nothing of
# vehicles or DBC databases; shares only the Frame value type with dbc.
add_library(hilemu_can_io
  bus_event.cpp
  candump_format.cpp
  error_frame.cpp
  id_filter.cpp
  kernel_frame.cpp
  link_monitor.cpp
  socketcan_bus.cpp)
add_library(hilemu::can_io ALIAS hilemu_can_io)
target_link_libraries(hilemu_can_io
  PUBLIC hilemu::compile_options hilemu::frame Boost::headers spdlog::spdlog
  PRIVATE fmt::fmt Threads::Threads)
