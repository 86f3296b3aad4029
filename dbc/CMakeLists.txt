# The DBC library: parser, database model, signal codec. Depends on the standard library and
# the CAN vocabulary (hilemu::can) and the common helpers (hilemu::common) only.
add_library(hilemu_dbc
  attribute.cpp
  bit_layout.cpp
  codec.cpp
  database.cpp
  database_builder.cpp
  overlap_check.cpp
  diagnostic.cpp
  message.cpp
  name_suggestion.cpp
  parser.cpp
  signal.cpp
  text_encoding.cpp
  value_table.cpp)
add_library(hilemu::dbc ALIAS hilemu_dbc)
target_link_libraries(hilemu_dbc PUBLIC hilemu::can PRIVATE hilemu::common hilemu::compile_options)
