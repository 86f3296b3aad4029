# The can layer: the CAN vocabulary every other layer shares. The Frame value type, the frame with its
# channel and time, the candump/cansend text forms, interface names and the frame-log reader/writer interface. Knows
# nothing of DBC databases, SocketCAN or vehicles.
add_library(hilemu_can
  asc_log.cpp
  blf_log.cpp
  candump_format.cpp
  candump_log.cpp
  civil_time.cpp
  frame_log.cpp
  frame_log_formats.cpp
  interface_name.cpp
  text_line_reader.cpp
  time_ordered_frames.cpp
  vector_channels.cpp)
add_library(hilemu::can ALIAS hilemu_can)
# BLF's LOG_CONTAINER objects are zlib streams (Debian zlib1g-dev).
find_package(ZLIB REQUIRED)
target_link_libraries(hilemu_can PUBLIC hilemu::compile_options PRIVATE ZLIB::ZLIB)
