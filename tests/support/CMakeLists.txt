# Shared test helpers. hilemu_test_support: the allocation counter, which replaces the global
# operator new/delete of every test binary that links it (one definition for dbc, can_io, emulator
# and application tests).
add_library(hilemu_test_support STATIC allocation_counter.cpp)
add_library(hilemu::test_support ALIAS hilemu_test_support)
target_link_libraries(hilemu_test_support PUBLIC hilemu::compile_options)
