# The bottom of the tree: small vocabulary every layer may use (the vehicle model included, which must
# not depend on dbc or can): the one "did you mean" rule and the error base with its exit status.
# Depends on the standard library only.
add_library(hilemu_common
  error.cpp
  name_suggestion.cpp)
add_library(hilemu::common ALIAS hilemu_common)
target_link_libraries(hilemu_common PUBLIC hilemu::compile_options)
