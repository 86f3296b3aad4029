# Tests of the DBC library.

# Hand-written tests of the grammar, the diagnostics and the codec (no external files). The
# allocation counter (hilemu::test_support) replaces global operator new in this binary to prove the
# per-frame paths allocate nothing.
add_executable(dbc_tests
  allocation_test.cpp
  bit_layout_test.cpp
  codec_test.cpp
  name_and_text_test.cpp
  overlap_check_test.cpp
  parser_diagnostics_test.cpp
  parser_grammar_test.cpp
  vector_details_test.cpp
  vehicle_database_test.cpp)
target_compile_definitions(dbc_tests PRIVATE HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(dbc_tests PRIVATE hilemu::dbc hilemu::compile_options hilemu::test_support GTest::gtest_main)
gtest_discover_tests(dbc_tests PROPERTIES LABELS unit)

# The real-world corpus and the reference vectors in ../shared (skipped when absent).
add_executable(dbc_corpus_tests
  allocation_test.cpp
  corpus_load_test.cpp
  dbc_vectors_test.cpp)
target_compile_definitions(dbc_corpus_tests PRIVATE
  HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HILEMU_SHARED_DIR="${HILEMU_SHARED_DIR}")
target_link_libraries(dbc_corpus_tests PRIVATE hilemu::dbc hilemu::compile_options hilemu::test_support
                      nlohmann_json::nlohmann_json GTest::gtest_main)
gtest_discover_tests(dbc_corpus_tests TEST_FILTER "-NoAllocation.*" PROPERTIES LABELS corpus)

# `hilemu dbc` on the hand-written files of Vector's details (issue 13): run as a user runs it, with the
# checks of tests/hilemu/expect_output.cmake.
set(details "${CMAKE_CURRENT_SOURCE_DIR}/data")
function(dbc_details_cli_test name)
  cmake_parse_arguments(PARSE_ARGV 1 test "" "" "ARGS;CHECKS")
  list(JOIN test_ARGS "|" command)
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:hilemu>|${command}" ${test_CHECKS}
                                -P ${PROJECT_SOURCE_DIR}/tests/hilemu/expect_output.cmake)
  set_tests_properties(${name} PROPERTIES LABELS unit)
endfunction()

# Before: 6 errors ("expected a DBC keyword ..., found '/'") and exit status 2.
dbc_details_cli_test(hilemu_dbc_info_accepts_line_comments_with_warnings
  ARGS dbc info ${details}/line_comments.dbc
  CHECKS "-DSTDOUT_REGEX=version   2.0\n  nodes     PANEL\n  1 messages, 2 signals.*0x200  DASH_STATUS  dlc 2"
         "-DSTDERR_REGEX=line_comments.dbc:2:15: warning: '//' comment is not DBC syntax.*line_comments.dbc:8:58: warning: '//' comment")
dbc_details_cli_test(hilemu_dbc_decode_with_line_comments
  ARGS dbc decode --quiet --single-line ${details}/line_comments.dbc ${details}/line_comments.log
  CHECKS "-DSTDOUT_REGEX=^\\(1700000000.000000\\) vcan0 200#C802 :: DASH_STATUS\\(Brightness: 100.0 %, Mode: 'Night'\\)\n$"
         -DEMPTY_STDERR=ON)

# Long names (SystemMessageLongSymbol, SystemSignalLongSymbol, SystemNodeLongSymbol). Before: info and
# decode printed the truncated names and encode by the real name failed ("no message ...").
dbc_details_cli_test(hilemu_dbc_info_shows_long_names
  ARGS dbc info ${details}/long_names.dbc
  CHECKS "-DSTDOUT_REGEX=nodes     FrontLeftDoorControlModuleForBodyDomain GATEWAY\n.*0x400  DoorStatusFrontLeftDoorModuleExtendedInfo \\(BO_ DoorStatusFrontLeftDoorModule_0\\)  dlc 2  cycle -  -  senders FrontLeftDoorControlModuleForBodyDomain,GATEWAY\n.*WindowPositionFrontLeftPercentOpen +0 +8"
         -DEMPTY_STDERR=ON)
dbc_details_cli_test(hilemu_dbc_decode_prints_long_names
  ARGS dbc decode --single-line ${details}/long_names.dbc ${details}/long_names.log
  CHECKS "-DSTDOUT_REGEX=^\\(1700000000.000000\\) vcan0 400#C801 :: DoorStatusFrontLeftDoorModuleExtendedInfo\\(WindowPositionFrontLeftPercentOpen: 100.0 %, LockState: 'Locked'\\)\n$"
         -DEMPTY_STDERR=ON)
dbc_details_cli_test(hilemu_dbc_encode_by_long_names
  ARGS dbc encode ${details}/long_names.dbc DoorStatusFrontLeftDoorModuleExtendedInfo WindowPositionFrontLeftPercentOpen=100 LockState=Locked
  CHECKS "-DSTDOUT_REGEX=^400#C801\n$" -DEMPTY_STDERR=ON)
dbc_details_cli_test(hilemu_dbc_encode_by_short_names_with_a_note
  ARGS dbc encode ${details}/long_names.dbc DoorStatusFrontLeftDoorModule_0 WindowPositionFrontLeftPercent_0=100 LockState=Locked
  CHECKS "-DSTDOUT_REGEX=^400#C801\n$"
         "-DSTDERR_REGEX=^hilemu dbc encode: note: 'DoorStatusFrontLeftDoorModule_0' is the short name of message 'DoorStatusFrontLeftDoorModuleExtendedInfo' \\(SystemMessageLongSymbol\\)\nhilemu dbc encode: note: 'WindowPositionFrontLeftPercent_0' is the short name of signal 'WindowPositionFrontLeftPercentOpen' \\(SystemSignalLongSymbol\\)\n$")

# Integers beyond 2^53 (factor 1, offset 0: the raw integer is the value) and a factor finer than 12
# decimals. Before: 18446744073709551616 for 2^64 - 1, -9223372036854775808 for -(2^63 - 1),
# -0.000000003662 for -3.6622e-09, and encode refused 2^64 - 1 and any 0x value.
dbc_details_cli_test(hilemu_dbc_decode_wide_integers_and_fine_factors_exactly
  ARGS dbc decode --single-line ${details}/wide_values.dbc ${details}/wide_values.log
  CHECKS -DEXPECTED_STDOUT=${details}/wide_values.decoded -DEMPTY_STDERR=ON)
foreach(case IN ITEMS
    "unsigned_maximum|TIMESTAMP|Nanoseconds=18446744073709551615|^620#FFFFFFFFFFFFFFFF\n$"
    "unsigned_hex|TIMESTAMP|Nanoseconds=0xFFFFFFFFFFFFFFFE|^620#FEFFFFFFFFFFFFFF\n$"
    "two_to_53_plus_one|TIMESTAMP|Nanoseconds=9007199254740993|^620#0100000000002000\n$"
    "signed_minimum_plus_one|POSITION|Offset=-9223372036854775807|^621#8000000000000001\n$"
    "signed_minimum_hex|POSITION|Offset=-0x8000000000000000|^621#8000000000000000\n$"
    "signed_maximum|POSITION|Offset=9223372036854775807|^621#7FFFFFFFFFFFFFFF\n$"
    "fine_factor|CURRENT_SENSE|Current=-3.6622e-09|Voltage=12.345|Scaled=6|^622#FFFFFFFF39300300\n$")
  string(REPLACE "|" ";" fields "${case}")
  list(POP_FRONT fields label message)
  list(POP_BACK fields frame)
  dbc_details_cli_test(hilemu_dbc_encode_exactly_${label}
    ARGS dbc encode ${details}/wide_values.dbc ${message} ${fields}
    CHECKS "-DSTDOUT_REGEX=${frame}" -DEMPTY_STDERR=ON)
endforeach()
dbc_details_cli_test(hilemu_dbc_encode_refuses_two_to_the_64
  ARGS dbc encode ${details}/wide_values.dbc TIMESTAMP Nanoseconds=18446744073709551616
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=^hilemu dbc encode: TIMESTAMP.Nanoseconds: 18446744073709551616 does not fit 64 unsigned bits\n$")
dbc_details_cli_test(hilemu_dbc_encode_refuses_two_to_the_63_for_a_signed_signal
  ARGS dbc encode ${details}/wide_values.dbc POSITION Offset=9223372036854775808
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=^hilemu dbc encode: POSITION.Offset: 9223372036854775808 does not fit 64 signed bits\n$")
# The JSON output: 64-bit integers as number tokens with all their digits (a reader that keeps
# integers, like Python's json or nlohmann, gets them exactly).
dbc_details_cli_test(hilemu_dbc_decode_json_keeps_64_bit_integers_exact
  ARGS dbc decode --json ${details}/wide_values.dbc ${details}/wide_values.log
  CHECKS -DEXPECTED_STDOUT=${details}/wide_values.json -DEMPTY_STDERR=ON)
dbc_details_cli_test(hilemu_dbc_encode_json_reads_the_frame_back
  ARGS dbc encode --json ${details}/wide_values.dbc TIMESTAMP Nanoseconds=0xFFFFFFFFFFFFFFFF
  CHECKS "-DSTDOUT_REGEX=^\\{\"frame\":\"620#FFFFFFFFFFFFFFFF\",\"message\":\"TIMESTAMP\",\"signals\":\\{\"Nanoseconds\":18446744073709551615\\}\\}\n$"
         -DEMPTY_STDERR=ON)
dbc_details_cli_test(hilemu_dbc_decode_json_uses_long_names_and_labels
  ARGS dbc decode --json ${details}/long_names.dbc ${details}/long_names.log
  CHECKS "-DSTDOUT_REGEX=\"message\":\"DoorStatusFrontLeftDoorModuleExtendedInfo\",\"signals\":\\{\"WindowPositionFrontLeftPercentOpen\":100.0,\"LockState\":1\\},\"labels\":\\{\"LockState\":\"Locked\"\\}\\}\n$"
         -DEMPTY_STDERR=ON)

# Issue 13's acceptance: `hilemu dbc info` loads every database the reference reader (Debian's
# python3-canmatrix) loads, here and in the shared corpus when present, and refuses the files of
# data/refused (each would be a wrong database) with a located reason. Skipped without python3-canmatrix.
add_test(NAME hilemu_dbc_info_loads_what_the_reference_loads
         COMMAND ${HILEMU_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reference_loads.py $<TARGET_FILE:hilemu>
                 --refused ${details}/refused ${details} ${HILEMU_SHARED_DIR}/dbc/opendbc
                 ${HILEMU_SHARED_DIR}/dbc/opendbc_generated)
set_tests_properties(hilemu_dbc_info_loads_what_the_reference_loads PROPERTIES LABELS unit SKIP_RETURN_CODE 77
                     TIMEOUT 300)
