# The CAN frame value type, shared by dbc and can_io.
add_library(hilemu_frame INTERFACE)
add_library(hilemu::frame ALIAS hilemu_frame)
target_link_libraries(hilemu_frame INTERFACE hilemu::compile_options)

# The DBC library: parser, database model, signal codec. Depends on the standard library and
# hilemu::frame only.
add_library(hilemu_dbc
  attribute.cpp
  bit_layout.cpp
  codec.cpp
  database.cpp
  database_builder.cpp
  diagnostic.cpp
  message.cpp
  name_suggestion.cpp
  parser.cpp
  signal.cpp
  text_encoding.cpp
  value_table.cpp)
add_library(hilemu::dbc ALIAS hilemu_dbc)
target_link_libraries(hilemu_dbc PUBLIC hilemu::frame PRIVATE hilemu::compile_options)
