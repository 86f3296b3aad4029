# The bottom of the layers: small vocabulary every layer may share (the error base and its exit
# status). Knows nothing of CAN, vehicles or time; depends on the standard library only.
add_library(hilemu_common
  error.cpp)
add_library(hilemu::common ALIAS hilemu_common)
target_link_libraries(hilemu_common PUBLIC hilemu::compile_options)
