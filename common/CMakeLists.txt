# The bottom of the tree: small helpers that every layer may use (the vehicle model included, which
# must not depend on dbc or can). Depends on the standard library only.
add_library(hilemu_common
  name_suggestion.cpp)
add_library(hilemu::common ALIAS hilemu_common)
target_link_libraries(hilemu_common PUBLIC hilemu::compile_options)
