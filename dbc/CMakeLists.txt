# The CAN frame value type, shared by dbc and can_io.
add_library(hilemu_frame INTERFACE)
add_library(hilemu::frame ALIAS hilemu_frame)
target_link_libraries(hilemu_frame INTERFACE hilemu::compile_options)

# The DBC library (parser, database, codec) is added here by the DBC work.
