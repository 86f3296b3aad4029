# The layer rules of docs/design.md (which folder may include which; no clock, socket, log format or
# logger in the model and the session core), checked on the source text.
add_test(NAME layer_rules_hold COMMAND ${HILEMU_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py
                                       ${PROJECT_SOURCE_DIR})
set_tests_properties(layer_rules_hold PROPERTIES LABELS unit)
