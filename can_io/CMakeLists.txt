# The can_io layer: SocketCAN transport and the candump/cansend text formats. Knows nothing of
# vehicles or DBC databases; shares only the Frame value type with dbc.
add_library(hilemu_can_io
  candump_format.cpp)
add_library(hilemu::can_io ALIAS hilemu_can_io)
target_link_libraries(hilemu_can_io PUBLIC hilemu::frame PRIVATE hilemu::compile_options)
