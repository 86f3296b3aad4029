# The bottom of the tree: small vocabulary every layer may use (the vehicle model included, which must
# not depend on dbc or can): the one "did you mean" rule, the error base with its exit status, the
# bounded reading of a regular file and a file written whole or not at all, the depth of a TOML
# file's keys checked on its text (and toml_parse.hpp, header-only, the parse behind that check for the
# loaders, which link toml++ themselves). Depends on the standard library and POSIX only.
add_library(hilemu_common
  error.cpp
  name_suggestion.cpp
  regular_file.cpp
  replacing_file.cpp
  toml_key_depth.cpp)
add_library(hilemu::common ALIAS hilemu_common)
target_link_libraries(hilemu_common PUBLIC hilemu::compile_options)
