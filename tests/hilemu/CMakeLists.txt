# Tests of the `hilemu` program, run as a user runs it.
set(vehicle "${PROJECT_SOURCE_DIR}/dbc/hilemu_vehicle.dbc")
set(data "${CMAKE_CURRENT_SOURCE_DIR}/data")
set(expect "${CMAKE_CURRENT_SOURCE_DIR}/expect_output.cmake")

function(hilemu_cli_test name)
  cmake_parse_arguments(PARSE_ARGV 1 test "" "" "ARGS;CHECKS")
  list(JOIN test_ARGS "|" command)
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:hilemu>|${command}" ${test_CHECKS} -P ${expect})
  set_tests_properties(${name} PROPERTIES LABELS unit)
endfunction()

hilemu_cli_test(hilemu_dbc_info_lists_messages_and_signals
  ARGS dbc info ${vehicle}
  CHECKS "-DSTDOUT_REGEX=0x100  DRIVER_STEERING  dlc 8  cycle 10 ms  Cyclic  senders DRIVER.*SteeringWheelAngleCommand +16 +16  Intel  signed +0.1 +0 +\\[-1080, 1080\\]  deg"
         -DEMPTY_STDERR=ON)
hilemu_cli_test(hilemu_dbc_info_reports_warnings_with_position
  ARGS dbc info ${data}/duplicate_id.dbc
  CHECKS "-DSTDERR_REGEX=duplicate_id.dbc:5:1: warning: message 'Second' has the same id 0x100")
hilemu_cli_test(hilemu_dbc_info_quiet_hides_warnings
  ARGS dbc info --quiet ${data}/duplicate_id.dbc
  CHECKS -DEMPTY_STDERR=ON)
hilemu_cli_test(hilemu_dbc_info_strict_refuses_warnings
  ARGS dbc info --strict ${data}/duplicate_id.dbc
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=duplicate_id.dbc:5:1: error: .*database not loaded")
hilemu_cli_test(hilemu_dbc_info_missing_file
  ARGS dbc info ${data}/no_such.dbc
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=no_such.dbc: error: no such file")

# decode: the expected outputs were checked by hand against the bit layouts of hilemu_vehicle.dbc.
hilemu_cli_test(hilemu_dbc_decode_log_file
  ARGS dbc decode ${vehicle} ${data}/vehicle.log
  CHECKS -DEXPECTED_EXIT=2 -DEXPECTED_STDOUT=${data}/vehicle.decoded
         "-DSTDERR_REGEX=vehicle.log:7: warning: frame 230#55E120 has 3 bytes.*vehicle.log:9:27: error: expected a CAN id")
hilemu_cli_test(hilemu_dbc_decode_stdin_single_line
  ARGS dbc decode --single-line ${vehicle}
  CHECKS -DINPUT=${data}/vehicle.log -DEXPECTED_EXIT=2 -DEXPECTED_STDOUT=${data}/vehicle.decoded-single-line
         "-DSTDERR_REGEX=<stdin>:9:27: error")
add_test(NAME hilemu_dbc_decode_streams_line_by_line
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/decode_streams.py $<TARGET_FILE:hilemu> ${vehicle})
set_tests_properties(hilemu_dbc_decode_streams_line_by_line PROPERTIES LABELS unit TIMEOUT 30)

# hilemu scenario --junit FILE (label unit, offline): the FMVSS 126 series on b_segment with and without the
# ESC stand-in, parsed with xml.etree as a CI server reads it: one test case per run and the A
# determination, failures exactly where the verdict failed with its reason, exit status 0 / 1 unchanged;
# hilemu run --junit without --scenario is a usage error (exit 2).
add_test(NAME hilemu_junit_report_has_one_test_case_per_fmvss126_run_and_fails_exactly_the_failed_runs
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/junit_report_test.py $<TARGET_FILE:hilemu>)
set_tests_properties(hilemu_junit_report_has_one_test_case_per_fmvss126_run_and_fails_exactly_the_failed_runs
                     PROPERTIES LABELS unit TIMEOUT 120)

hilemu_cli_test(hilemu_dbc_encode_prints_cansend_frame
  ARGS dbc encode ${vehicle} DRIVER_STEERING SteeringWheelAngleCommand=-12.3 DriverTorque=1.5
  CHECKS "-DSTDOUT_REGEX=^100#000085FF00009600\n$" -DEMPTY_STDERR=ON)
hilemu_cli_test(hilemu_dbc_encode_accepts_value_names_and_ids
  ARGS dbc encode ${vehicle} 0x3F0 StatusPage=InputHealth EmulatorState=Running InputTimeoutDriverPedals=TimedOut
  CHECKS "-DSTDOUT_REGEX=^3F0#0020020001000000\n$")
hilemu_cli_test(hilemu_dbc_encode_suggests_close_signal_names
  ARGS dbc encode ${vehicle} DRIVER_PEDALS GearReqest=D
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=no signal 'GearReqest'; did you mean 'GearRequest'\\?")
hilemu_cli_test(hilemu_dbc_encode_suggests_close_message_names
  ARGS dbc encode ${vehicle} DRIVR_PEDALS
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=no message 'DRIVR_PEDALS'.*did you mean 'DRIVER_PEDALS'\\?")
hilemu_cli_test(hilemu_dbc_encode_refuses_out_of_range
  ARGS dbc encode ${vehicle} DRIVER_PEDALS AcceleratorPedal=130
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=AcceleratorPedal: 130 is outside \\[0, 100\\] %")
hilemu_cli_test(hilemu_dbc_encode_refuses_unselected_page_signal
  ARGS dbc encode ${vehicle} EMULATOR_STATUS StatusPage=1 WakeupLatencyMax=3
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=WakeupLatencyMax: it is not selected by the multiplexer value of StatusPage \\(set StatusPage=0\\)")
hilemu_cli_test(hilemu_dbc_encode_refuses_non_numbers
  ARGS dbc encode ${vehicle} DRIVER_PEDALS GearRequest=X
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=value 'X' for GearRequest is not a number nor one of P, R, N, D")
# With the mapping, encode fills in the alive counter and the CRC (AUTOSAR CRC8H2F over data id 0x100,
# low byte first, then bytes 1-7). The expected CRCs 0x58 and 0xAC were computed independently with
# python3-crcmod (mkCrcFun(0x12F, initCrc=0, xorOut=0xFF)), as tools/example_ecu.py does: a frame
# typed with cansend is then accepted by hilemu run, which rejects a CRC of 0.
set(shipped_mapping "${PROJECT_SOURCE_DIR}/dbc/hilemu_vehicle.mapping.toml")
hilemu_cli_test(hilemu_dbc_encode_with_mapping_fills_counter_and_crc
  ARGS dbc encode ${vehicle} DRIVER_STEERING SteeringWheelAngleCommand=90 --mapping ${shipped_mapping}
  CHECKS "-DSTDOUT_REGEX=^100#5800840300000000\n$" -DEMPTY_STDERR=ON)
hilemu_cli_test(hilemu_dbc_encode_with_mapping_next_counter_changes_crc
  ARGS dbc encode ${vehicle} DRIVER_STEERING SteeringWheelAngleCommand=90 --mapping ${shipped_mapping} --counter 1
  CHECKS "-DSTDOUT_REGEX=^100#AC01840300000000\n$" -DEMPTY_STDERR=ON)
hilemu_cli_test(hilemu_dbc_encode_refuses_a_counter_the_signal_cannot_hold
  ARGS dbc encode ${vehicle} DRIVER_STEERING --mapping ${shipped_mapping} --counter 16
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=--counter 16 does not fit DRIVER_STEERING_Counter \\(0..15\\)")
hilemu_cli_test(hilemu_dbc_encode_counter_needs_a_mapping
  ARGS dbc encode ${vehicle} DRIVER_STEERING --counter 3
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=--counter needs --mapping")
# Issue 10, point 9: -1 used to wrap to 18446744073709551615.
hilemu_cli_test(hilemu_dbc_encode_refuses_a_negative_counter
  ARGS dbc encode ${vehicle} DRIVER_STEERING --mapping ${shipped_mapping} --counter -1
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=^--counter: -1 is negative; an alive counter is 0 or more\n")

# The repository's own hand-written DBC files (tests/dbc/data/README.md), always: `dbc info` reads each
# without a warning and shows what its grammar declares; `dbc encode` gives the bytes worked out by hand
# (the frames in NAME.log) and `dbc decode` of NAME.log gives back the values (NAME.decoded).
set(own "${PROJECT_SOURCE_DIR}/tests/dbc/data")
hilemu_cli_test(hilemu_dbc_info_own_chassis
  ARGS dbc info ${own}/chassis.dbc
  CHECKS "-DSTDOUT_REGEX=version   chassis 2.1\n  bus type  CAN\n  nodes     GATEWAY BRAKES STEERING\n  3 messages, 9 signals.*0x200  WHEEL_SPEEDS  dlc 8  cycle 10 ms  Cyclic.*YawRate +39 +16  Motorola  signed +0.01.*Temperature +55 +8  Motorola  unsigned  1 +-40.*0x18FF1234  BODY_STATUS  dlc 4  cycle -  Event.*0x750  STEERING_TORQUE  dlc 3  cycle 20 ms"
         -DEMPTY_STDERR=ON)
hilemu_cli_test(hilemu_dbc_info_own_multiplexed
  ARGS dbc info ${own}/multiplexed.dbc
  CHECKS "-DSTDOUT_REGEX=2 messages, 11 signals.*DIAGNOSTICS  dlc 8 .* multiplexed.*Page +M +0 +8.*Group +m2\\(Page\\)M +8 +8.*SensorB +m1-3,7\\(Group\\) +16 +16.*SIMPLE_MUX .*Low +m0 +1 +7"
         -DEMPTY_STDERR=ON)
hilemu_cli_test(hilemu_dbc_info_own_fd_and_float
  ARGS dbc info ${own}/fd_and_float.dbc
  CHECKS "-DSTDOUT_REGEX=3 messages, 7 signals.*0x400  RADAR_OBJECT  dlc 64 .*CAN FD \\(BRS\\)\n.*Distance +0 +32  Intel  float.*RelativeSpeed +32 +64  Intel  double.*0x00000800  RADAR_STATUS  dlc 12 .*  CAN FD\n.*0x401  RADAR_CLASSIC  dlc 8  cycle -  -  senders RADAR\n"
         -DEMPTY_STDERR=ON)
hilemu_cli_test(hilemu_dbc_info_own_crlf_quirks
  ARGS dbc info ${own}/crlf_quirks.dbc
  CHECKS "-DSTDOUT_REGEX=version   quirks\n  nodes     PANEL\n  1 messages, 2 signals.*0x0F0  STEERING_PANEL  dlc 2 .*Angle +7 +12  Motorola  signed +0.1 .*Flags +11 +4  Motorola  unsigned"
         -DEMPTY_STDERR=ON)
foreach(case IN ITEMS
    "chassis|WHEEL_SPEEDS|WheelSpeedFL=50.25|WheelSpeedFR=100|YawRate=-12.5|Temperature=25|^200#A1131027FB1E4100\n$"
    "chassis|BODY_STATUS|Door=Ajar|Lights=On|Odometer=12345.6|^18FF1234#0640E201\n$"
    "chassis|STEERING_TORQUE|Torque=-1.5|Angle=-6|^750#203EFD\n$"
    "multiplexed|DIAGNOSTICS|Page=0|Voltage=12.5|Current=-3.2|Sequence=9|^300#00D430C0FE000009\n$"
    "multiplexed|DIAGNOSTICS|Page=2|Group=0|SensorA=-5|^300#0200CEFF00000000\n$"
    "multiplexed|DIAGNOSTICS|Page=2|Group=7|SensorB=20|^300#0207F00000000000\n$"
    "multiplexed|SIMPLE_MUX|Selector=1|High=200|^301#01C8\n$"
    "fd_and_float|RADAR_OBJECT|Distance=12.5|RelativeSpeed=-2.25|ObjectClass=3|Checksum=171|^400##10000484100000000000002C0030000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000AB\n$"
    "fd_and_float|RADAR_STATUS|Temperature=-1.5|Blocked=1|^00000800##0F10F00000000000000000001\n$"
    "crlf_quirks|STEERING_PANEL|Angle=-10|Flags=All|^0F0#F9CF\n$")
  string(REPLACE "|" ";" fields "${case}")
  list(POP_FRONT fields file message)
  list(POP_BACK fields frame)
  list(GET fields -1 last_signal)
  string(REGEX REPLACE "=.*" "" last_signal "${last_signal}")
  hilemu_cli_test(hilemu_dbc_encode_own_${file}_${message}_up_to_${last_signal}
    ARGS dbc encode ${own}/${file}.dbc ${message} ${fields}
    CHECKS "-DSTDOUT_REGEX=${frame}" -DEMPTY_STDERR=ON)
endforeach()
foreach(file IN ITEMS chassis multiplexed fd_and_float crlf_quirks)
  hilemu_cli_test(hilemu_dbc_decode_own_${file}
    ARGS dbc decode --single-line ${own}/${file}.dbc ${own}/${file}.log
    CHECKS -DEXPECTED_STDOUT=${own}/${file}.decoded -DEMPTY_STDERR=ON)
endforeach()
hilemu_cli_test(hilemu_dbc_encode_own_refuses_a_signal_of_another_group
  ARGS dbc encode ${own}/multiplexed.dbc DIAGNOSTICS Page=2 Group=1 SensorA=1
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=SensorA: it is not selected by the multiplexer value of Group \\(set Group=0\\)")

# The shared corpus (tests/CMakeLists.txt: HILEMU_SHARED_DIR). Without it the script prints the skip
# marker, which SKIP_REGULAR_EXPRESSION turns into a skip (CMake 3.25 has no cmake_language(EXIT)).
add_test(NAME hilemu_dbc_info_prints_every_corpus_database
         COMMAND ${CMAKE_COMMAND} -DHILEMU=$<TARGET_FILE:hilemu> -DCORPUS=${HILEMU_SHARED_DIR}/dbc
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/info_corpus.cmake)
set_tests_properties(hilemu_dbc_info_prints_every_corpus_database PROPERTIES LABELS corpus
                     SKIP_REGULAR_EXPRESSION "hilemu-test-skipped: ")

# hilemu scenario: CSV header, summary JSON, errors (GoogleTest driving the real program).
add_executable(hilemu_scenario_tests scenario_command_test.cpp)
target_link_libraries(hilemu_scenario_tests PRIVATE hilemu::emulator GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(hilemu_scenario_tests PRIVATE HILEMU_EXECUTABLE="$<TARGET_FILE:hilemu>"
                                                         HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(hilemu_scenario_tests hilemu)
hilemu_discover_tests(hilemu_scenario_tests FULL_SERIES Fmvss126Command.WritesEveryRunAndTheTableAndExitsOneWhenTheCarFails)

# hilemu run: the mapping as the command line reports it (no bus needed for --check).
# Fault schedules (docs/faults.md): the shipped examples load; a bad one stops the run before it starts
# with every error at its place and the closest names.
hilemu_cli_test(hilemu_run_check_accepts_the_shipped_sensor_fault_schedule
  ARGS run --check --faults ${PROJECT_SOURCE_DIR}/hil/faults/examples/sensor_faults.toml
  CHECKS -DEMPTY_STDERR=ON)
hilemu_cli_test(hilemu_run_check_accepts_the_shipped_bus_fault_schedule
  ARGS run --check --faults ${PROJECT_SOURCE_DIR}/hil/faults/examples/bus_disturbance.toml
  CHECKS -DEMPTY_STDERR=ON)
hilemu_cli_test(hilemu_run_refuses_a_bad_fault_schedule_with_located_errors
  ARGS run --check --faults ${data}/bad_faults.toml
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=bad_faults.toml:4:10: error: fault 'fault-1': no signal 'YawRat' in YAW_ACCEL \\(did you mean 'YawRate'\\?\\)\n.*bad_faults.toml:9:11: error: fault 'fault-2': no output message 'YAW_ACEL' \\(did you mean 'YAW_ACCEL'\\?\\)\n.*bad_faults.toml:11:7: error: fault 'fault-2': 'end' \\(2 s, tick 2000\\) is not after 'start'")
# The pause after each run of a live scenario is a length of time: 0 to 600 s.
hilemu_cli_test(hilemu_run_refuses_a_negative_pause_between_runs
  ARGS run --check --scenario step_steer --between-runs -1
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=--between-runs -1: expected 0 to 600 s")
hilemu_cli_test(hilemu_run_check_prints_the_resolved_shipped_mapping
  ARGS run --check
  CHECKS "-DSTDOUT_REGEX=on model fault stop the vehicle outputs.*SteeringWheelAngleCommand +-> steering_wheel_angle.*EMULATOR_STATUS \\(0x3F0\\): every 100 ms from 7 ms.*3 pages"
         -DEMPTY_STDERR=ON)
hilemu_cli_test(hilemu_run_reports_every_mapping_error_with_its_position
  ARGS run --check --mapping ${data}/typos.mapping.toml
  CHECKS -DEXPECTED_EXIT=2
         "-DSTDERR_REGEX=typos.mapping.toml:3:9: error: \\[inputs.DRIVER_STEERING\\]: no signal 'SteeringWheelAngleComand' in DRIVER_STEERING \\(0x100\\) \\(did you mean 'SteeringWheelAngleCommand'.*typos.mapping.toml:6:19: error: .*no output 'yaw_rat' \\(did you mean 'yaw_rate'.*2 errors; mapping not loaded")
# Errors name a mapping as it was given, as a compiler names its files (the setup keeps the absolute path).
hilemu_cli_test(hilemu_run_names_a_relative_mapping_as_given_in_its_errors
  ARGS run --check --mapping typos.mapping.toml
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=(^|\n)typos.mapping.toml:3:9: error: .*\ntypos.mapping.toml: 2 errors; mapping not loaded")
set_tests_properties(hilemu_run_names_a_relative_mapping_as_given_in_its_errors PROPERTIES WORKING_DIRECTORY ${data})
# ... and so a fault schedule (and a road, a preset): they were named by their absolute paths.
hilemu_cli_test(hilemu_run_names_a_relative_fault_schedule_as_given_in_its_errors
  ARGS run --check --faults bad_faults.toml
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=(^|\n)bad_faults.toml:4:10: error: fault 'fault-1': no signal 'YawRat'")
set_tests_properties(hilemu_run_names_a_relative_fault_schedule_as_given_in_its_errors PROPERTIES WORKING_DIRECTORY ${data})
# A schedule without faults is read (replaying a faulted recording without them), and said.
hilemu_cli_test(hilemu_run_warns_of_a_fault_schedule_without_faults
  ARGS run --check --faults no_faults.toml
  CHECKS "-DSTDERR_REGEX=no_faults.toml: warning: no \\[\\[fault\\]\\] in the schedule: the run injects no fault")
set_tests_properties(hilemu_run_warns_of_a_fault_schedule_without_faults PROPERTIES WORKING_DIRECTORY ${data})
# The exit-status contract (README "Exit status"): 2 for usage and input errors in every command.
hilemu_cli_test(hilemu_exit_status_two_for_an_unknown_option
  ARGS run --no-such-option
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=--no-such-option")
# Lock-step: a wait for the ECU bounded by nothing would hang a run whose ECU never comes.
hilemu_cli_test(hilemu_run_refuses_a_lock_step_timeout_of_zero
  ARGS run --lock-step --lock-step-timeout 0
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=--lock-step-timeout: Value 0 not in range 1 to 3600000")
# hilemu run --scenario: the manoeuvre is resolved before anything starts, with the offline verb's names.
hilemu_cli_test(hilemu_run_check_names_the_scenario_and_its_options
  ARGS run --scenario step_steer --scenario-option speed=60 --check
  CHECKS "-DSTDOUT_REGEX=scenario step_steer \\([0-9]+ phases, at most [0-9.]+ s, from 60 km/h\\), speed controller seed001")
hilemu_cli_test(hilemu_run_refuses_an_unknown_scenario_with_a_suggestion
  ARGS run --scenario step_stear --check
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=unknown scenario 'step_stear' \\(did you mean step_steer")
hilemu_cli_test(hilemu_run_refuses_an_option_the_scenario_does_not_have
  ARGS run --scenario step_steer --scenario-option spede=60 --check
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=scenario step_steer has no option --spede")
# Faults act on the bus: an offline scenario has none, so `hilemu scenario --faults` says where they do work.
hilemu_cli_test(hilemu_scenario_with_faults_points_to_the_live_run
  ARGS scenario step_steer --faults sensor_faults.toml
  CHECKS -DEXPECTED_EXIT=2
         "-DSTDERR_REGEX=--faults acts on the bus, and an offline scenario has none: run the scenario live, hilemu run --scenario step_steer --faults")
hilemu_cli_test(hilemu_run_refuses_a_scenario_option_without_a_scenario
  ARGS run --scenario-option speed=60 --check
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=--scenario-option needs --scenario NAME")
# A series runs live (the vehicle reset between runs): --check describes it.
hilemu_cli_test(hilemu_run_check_describes_a_series_scenario
  ARGS run --scenario fmvss126 --check
  CHECKS -DEXPECTED_EXIT=0 "-DSTDOUT_REGEX=scenario fmvss126 \\(a series of runs, the vehicle reset between them")
# The scenario sets the start speed: --speed beside it is refused, not silently overridden.
hilemu_cli_test(hilemu_run_refuses_speed_beside_a_scenario
  ARGS run --scenario step_steer --speed 50 --check
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=--speed: the scenario step_steer sets the start speed")
# Issue 10, point 9: an unknown command is an error, also with --help (CLI11 printed the main help, exit 0).
hilemu_cli_test(hilemu_unknown_command_with_help_is_an_error
  ARGS frobnicate --help
  CHECKS -DEXPECTED_EXIT=2 "-DSTDOUT_REGEX=^$"
         "-DSTDERR_REGEX=^hilemu: error: unknown command 'frobnicate'; the commands of hilemu are dbc, scenario, linearize, run, replay, log, ctl, sweep \\(hilemu --help\\)\n$")
hilemu_cli_test(hilemu_unknown_dbc_command_names_the_closest
  ARGS dbc infp --help
  CHECKS -DEXPECTED_EXIT=2 "-DSTDOUT_REGEX=^$"
         "-DSTDERR_REGEX=^hilemu: error: unknown command 'infp' \\(did you mean 'info'\\?\\); the commands of hilemu dbc are info, decode, encode")
hilemu_cli_test(hilemu_exit_status_two_for_a_missing_replay_source
  ARGS replay ${data}/no_such_recording --check
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=^hilemu replay: error: .*no_such_recording: no such file or directory")
hilemu_cli_test(hilemu_exit_status_two_for_a_missing_preset
  ARGS linearize --vehicle no_such_preset --speed 10
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=^hilemu linearize: error: no vehicle preset named 'no_such_preset'")
hilemu_cli_test(hilemu_exit_status_two_for_a_bad_value
  ARGS run --check --duration 1 --model no_such_model
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=^hilemu run: error: --model: unknown model 'no_such_model'")
hilemu_cli_test(hilemu_run_refuses_a_dbc_without_a_mapping
  ARGS run --check --dbc ${data}/duplicate_id.dbc
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=no mapping for .*duplicate_id.dbc: give --mapping FILE")
# Issue 10 point 6: numbers the model integrates into NaN (the bench then broadcast zeros as if
# running) are usage errors naming the option and its range (docs/model.md section 14).
foreach(bad -1 nan 0 inf 2.5)
  hilemu_cli_test(hilemu_run_refuses_friction_${bad}
    ARGS run --check --friction ${bad}
    CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=^hilemu run: error: --friction: ${bad} is outside \\(0, 2\\]")
endforeach()
foreach(bad nan 1e308 -1 inf)
  hilemu_cli_test(hilemu_run_refuses_speed_${bad}
    ARGS run --check --speed ${bad}
    CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=^hilemu run: error: --speed: .* km/h is outside \\[0, 400\\] km/h")
endforeach()
foreach(bad nan 1e308 0 -0.001)
  hilemu_cli_test(hilemu_run_refuses_step_${bad}
    ARGS run --check --step ${bad}
    CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=^hilemu run: error: --step: .* s is outside \\[0.0001, 0.01\\] s")
endforeach()
hilemu_cli_test(hilemu_run_accepts_friction_and_speed_at_their_bounds
  ARGS run --check --friction 2 --speed 400 --step 0.01
  CHECKS "-DSTDOUT_REGEX=EMULATOR_STATUS")
# Set-up files are read as regular files within 64 MiB (issue 10.7): /dev/zero was read into memory
# until killed (6 GB in 20 s). The TIMEOUT makes a hang a failure, not a stuck ctest.
hilemu_cli_test(hilemu_run_refuses_a_dbc_that_is_dev_zero_at_once
  ARGS run --check --dbc /dev/zero
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=^hilemu run: error: /dev/zero: is a character device, not a regular file")
hilemu_cli_test(hilemu_run_refuses_a_mapping_that_is_dev_zero_at_once
  ARGS run --check --mapping /dev/zero
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=^hilemu run: error: /dev/zero: is a character device, not a regular file")
hilemu_cli_test(hilemu_dbc_info_refuses_dev_zero_at_once
  ARGS dbc info /dev/zero
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=^/dev/zero: error: is a character device, not a regular file")
set_tests_properties(hilemu_run_refuses_a_dbc_that_is_dev_zero_at_once
                     hilemu_run_refuses_a_mapping_that_is_dev_zero_at_once
                     hilemu_dbc_info_refuses_dev_zero_at_once PROPERTIES TIMEOUT 20)
hilemu_cli_test(hilemu_replay_refuses_friction_nan
  ARGS replay ${data}/drive_60s.log --out - --duration 0.01 --friction nan
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=^hilemu replay: error: --friction: nan is outside \\(0, 2\\]")
hilemu_cli_test(hilemu_replay_refuses_speed_1e308
  ARGS replay ${data}/drive_60s.log --out - --duration 0.01 --speed 1e308
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=^hilemu replay: error: --speed: 1e\\+308 km/h is outside")
# A healthy replay says the model stayed finite (the "model" line a faulted run fills, exit 0).
hilemu_cli_test(hilemu_replay_summary_says_the_model_stayed_finite
  ARGS replay ${data}/drive_60s.log --out - --duration 1
  CHECKS "-DSTDERR_REGEX=\nmodel: 0 faults: finite throughout\n")

# Issue 10 point 9: output stamps are start + tick * step in int64 nanoseconds. A log that starts at
# 9223372035 s (the last second the candump reader accepts, 2262-04-11) replays to its last frame,
# stamps exact; run 2 s further, the stamps would pass the end of int64: a located error, where the
# sum once overflowed into negative stamps ("time stamp before 1970").
hilemu_cli_test(hilemu_replay_writes_output_stamps_up_to_2262
  ARGS replay ${data}/drive_at_2262.log --out -
  CHECKS "-DSTDOUT_REGEX=\\(9223372035\\.061000\\) vcan0 3F0#")
hilemu_cli_test(hilemu_replay_refuses_output_stamps_past_2262
  ARGS replay ${data}/drive_at_2262.log --out - --duration 2
  CHECKS -DEXPECTED_EXIT=2
  "-DSTDERR_REGEX=drive_at_2262.log:1: error: the replay's last tick 1999 at a step of 1000000 ns from the start 9223372035.000000 is past 9223372035.999999 s")

# The live control endpoint opens before the bus: what it refuses is refused natively (no vcan).
hilemu_cli_test(hilemu_run_control_never_replaces_a_file_that_is_not_a_socket
  ARGS run --iface vcan0 --control ${vehicle} --duration 1
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=--control .*hilemu_vehicle.dbc: a file that is not a socket is in the way")
hilemu_cli_test(hilemu_run_control_tcp_refuses_a_non_loopback_address
  ARGS run --iface vcan0 --control-tcp 192.0.2.1:7878 --duration 1
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=--control-tcp: 192.0.2.1 is not a loopback address.*--control-allow-remote")
# Allowing remote control with no TCP listener would read as "remote control is on" while nothing listens.
hilemu_cli_test(hilemu_run_control_allow_remote_needs_control_tcp
  ARGS run --iface vcan0 --control-allow-remote --duration 1
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=--control-allow-remote requires --control-tcp")
hilemu_cli_test(hilemu_ctl_without_a_run_says_it_cannot_connect
  ARGS ctl --socket ${CMAKE_CURRENT_BINARY_DIR}/no-such-run.sock status
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=no-such-run.sock: cannot connect")

# The application core (tools/hilemu, target hilemu::hil): mapping files, E2E protection, unit
# conversion, the deterministic session. Natively, no CAN needed.
add_executable(hilemu_core_tests
  background_task_test.cpp
  core_support.cpp
  e2e_protection_test.cpp
  e2e_resync_test.cpp
  fault_test.cpp
  live_runner_test.cpp
  mapping_buses_test.cpp
  mapping_file_test.cpp
  mapping_long_names_test.cpp
  model_fault_test.cpp
  model_inputs_test.cpp
  notice_and_timing_test.cpp
  session_test.cpp
  summary_test.cpp
  unit_conversion_test.cpp)
target_link_libraries(hilemu_core_tests PRIVATE hilemu::hil hilemu::test_support GTest::gmock GTest::gtest_main
                                                nlohmann_json::nlohmann_json)
target_compile_definitions(hilemu_core_tests PRIVATE HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(hilemu_core_tests PROPERTIES LABELS unit)

# The live emulator on a real kernel (label vcan: tools/test runs these in tools/vcan-vm) with real
# peers: raw sockets, cansend, candump and a python-can ECU (Debian's python3, which has python-can).
if(HILEMU_BUILD_VCAN_TESTS)  # the vcan tests down to endif() (top-level CMakeLists.txt)
find_program(HILEMU_SYSTEM_PYTHON_FOR_APP python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
add_executable(hilemu_vcan_tests
  core_support.cpp
  live_vcan_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/can_io/vcan_support.cpp)
target_link_libraries(hilemu_vcan_tests PRIVATE hilemu::hil fmt::fmt nlohmann_json::nlohmann_json GTest::gtest_main
                                                Threads::Threads)
target_compile_definitions(hilemu_vcan_tests PRIVATE
  HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HILEMU_EXECUTABLE="$<TARGET_FILE:hilemu>"
  HILEMU_SYSTEM_PYTHON="${HILEMU_SYSTEM_PYTHON_FOR_APP}")
add_dependencies(hilemu_vcan_tests hilemu)
gtest_discover_tests(hilemu_vcan_tests PROPERTIES LABELS vcan TIMEOUT 300)
# The example ESC (tools/example_ecu.py, StabilityControl) closing the loop over CAN through two sine
# with dwell manoeuvres at 6.5 A, with and without it (label vcan; wide thresholds: TCG timing).
add_test(NAME hilemu_run_example_esc_settles_a_sine_with_dwell_over_can
         COMMAND ${HILEMU_SYSTEM_PYTHON_FOR_APP} ${CMAKE_CURRENT_SOURCE_DIR}/esc_sine_with_dwell_vcan.py $<TARGET_FILE:hilemu>)
set_tests_properties(hilemu_run_example_esc_settles_a_sine_with_dwell_over_can PROPERTIES LABELS vcan TIMEOUT 600
                     SKIP_REGULAR_EXPRESSION "hilemu-test-skipped: ")

# Every fault kind of a schedule on the bus (hilemu run --faults, docs/faults.md): a python-can peer sees
# exactly the scheduled effect, by tick, against the same run replayed without faults (label vcan).
add_test(NAME hilemu_run_faults_every_kind_on_the_bus
         COMMAND ${HILEMU_SYSTEM_PYTHON_FOR_APP} ${CMAKE_CURRENT_SOURCE_DIR}/faults_vcan.py $<TARGET_FILE:hilemu>)
set_tests_properties(hilemu_run_faults_every_kind_on_the_bus PROPERTIES LABELS vcan TIMEOUT 900
                     SKIP_REGULAR_EXPRESSION "hilemu-test-skipped: ")

# The live control API over a real bus (label vcan): hilemu run --control --record driven by
# tools/hilemu_ctl.py, stopped by a command, then replay --check identical with the marker shown.
add_test(NAME hilemu_run_control_api_over_can_records_and_replays_identically
         COMMAND ${HILEMU_SYSTEM_PYTHON_FOR_APP} ${CMAKE_CURRENT_SOURCE_DIR}/control_vcan.py $<TARGET_FILE:hilemu>)
set_tests_properties(hilemu_run_control_api_over_can_records_and_replays_identically PROPERTIES LABELS vcan TIMEOUT 300
                     SKIP_REGULAR_EXPRESSION "hilemu-test-skipped: ")

endif()

# Record and replay (label unit): the recorder, the log readers, replay determinism and the pinned
# output of the shipped drive (tests/hilemu/data/drive_60s.log), `hilemu replay` as a user runs it.
add_executable(hilemu_replay_tests
  control_test.cpp
  core_support.cpp
  fault_replay_test.cpp
  multi_bus_test.cpp
  output_comparison_test.cpp
  recorder_test.cpp
  live_road_test.cpp
  live_scenario_test.cpp
  lock_step_test.cpp
  recording_trust_test.cpp
  replay_input_test.cpp
  replay_support.cpp
  replay_test.cpp
  scenario_inputs_test.cpp
  tir_warnings_test.cpp)
target_link_libraries(hilemu_replay_tests PRIVATE hilemu::hil hilemu::test_support GTest::gtest_main Threads::Threads
                                                  nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(hilemu_replay_tests PRIVATE HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                       HILEMU_EXECUTABLE="$<TARGET_FILE:hilemu>")
add_dependencies(hilemu_replay_tests hilemu)
# 300 s: the whole FMVSS 126 series recorded and replayed takes 39 s under ASan alone, and over 120 s with
# the machine loaded (tools/test runs the asan tests beside the VM, docs/testing.md).
hilemu_discover_tests(hilemu_replay_tests TIMEOUT 300
                      FULL_SERIES LiveScenario.ARecordedFmvss126SeriesReplaysToZeroDifferencesWithTheSameVerdict)

# Record and replay on a real kernel (label vcan, tools/vcan-vm): canplayer drives `hilemu run
# --record`, `hilemu replay --check` finds zero differences, canplayer plays the recorded input.log.
if(HILEMU_BUILD_VCAN_TESTS)  # the vcan tests down to endif() (top-level CMakeLists.txt)
add_executable(hilemu_replay_vcan_tests
  core_support.cpp
  replay_support.cpp
  replay_vcan_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/can_io/vcan_support.cpp)
target_link_libraries(hilemu_replay_vcan_tests PRIVATE hilemu::hil fmt::fmt GTest::gtest_main Threads::Threads)
target_compile_definitions(hilemu_replay_vcan_tests PRIVATE HILEMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                            HILEMU_EXECUTABLE="$<TARGET_FILE:hilemu>")
add_dependencies(hilemu_replay_vcan_tests hilemu)
gtest_discover_tests(hilemu_replay_vcan_tests PROPERTIES LABELS vcan TIMEOUT 300)
endif()
# An interface name the kernel would refuse is a usage error before anything opens (also for --check).
hilemu_cli_test(hilemu_run_check_refuses_an_interface_name_the_kernel_would_refuse
  ARGS run --check --iface averyveryverylongname0
  CHECKS -DEXPECTED_EXIT=2
    "-DSTDERR_REGEX=^hilemu run: error: --iface averyveryverylongname0: the interface name is 22 bytes long, the kernel takes 1 to 15")
# Ids with CAN_ERR_FLAG (bit 29) are error frames, as candump writes them: decode names them and
# their error classes, and a log of only those says why there is nothing to replay (issue 10 point 9).
hilemu_cli_test(hilemu_dbc_decode_names_error_frames_and_their_classes
  ARGS dbc decode ${vehicle} ${data}/error_frames_only.log
  CHECKS "-DSTDOUT_REGEX=20000100#8500000000000000 :: error frame: controller restarted\n.*20000004#0004000000000000 :: error frame: controller: rx error warning")
hilemu_cli_test(hilemu_replay_of_error_frames_only_says_they_are_no_inputs
  ARGS replay ${data}/error_frames_only.log --out -
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=no frame to replay: its 2 frames are all CAN error frames \\(id with CAN_ERR_FLAG 0x20000000\\)")

# hilemu log (issue 13): info tells the frames per channel and id and the error frames; convert renames
# channels and stops at the first bad line with its line:column (exit 2), or skips and counts it.
set(can_data ${PROJECT_SOURCE_DIR}/tests/can/data)
hilemu_cli_test(hilemu_log_info_counts_frames_per_channel_and_id_and_error_frames
  ARGS log info ${can_data}/fd_and_errors.blf
  CHECKS "-DSTDOUT_REGEX=\\(blf\\)\nrecords: 21: 12 frames \\(3 error frames\\), 9 other records, 0 skipped\ntime: 1700000000.000100000 \\.\\. 1700000001.000000000 \\(0.999900000 s\\)\nchannel can1: 3 frames, 2 error frames\n  0AB  1\n  321  1\n  7FF  1\nchannel vcan0: 6 frames, 1 error frames\n")
# A log of two buses as the loop drained them goes back in time (tests/can/data/two_buses_as_received.log):
# log info says how often and how far, which is what replay's reorder window has to cover.
hilemu_cli_test(hilemu_log_info_says_how_far_time_goes_back
  ARGS log info ${can_data}/two_buses_as_received.log
  CHECKS "-DSTDOUT_REGEX=time goes backwards: 3 frames earlier than one before them, by at most 0.000600000 s \\(hilemu replay puts frames back in time order within --reorder-window, default 1 s\\)\n")
hilemu_cli_test(hilemu_log_convert_to_standard_output_is_candump_text_without_a_format
  ARGS log convert ${can_data}/fd_and_errors.blf -
  CHECKS "-DSTDOUT_REGEX=^\\(1700000000.000100\\) ")
hilemu_cli_test(hilemu_log_convert_renames_channels
  ARGS log convert ${can_data}/fd_and_errors.asc - --format candump --channel can1=vcan1
  CHECKS "-DSTDOUT_REGEX=\\(1700000000.000300\\) vcan1 321##1000102030405060708090A0B T\n")
hilemu_cli_test(hilemu_log_convert_stops_at_a_bad_asc_line_with_its_line_and_column
  ARGS log convert ${can_data}/bad_line.asc - --format candump
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=bad_line.asc:3:49: error: expected data byte 4 of 4 \\(hex\\)")
hilemu_cli_test(hilemu_log_convert_lenient_skips_and_counts_a_bad_asc_line
  ARGS log convert ${can_data}/bad_line.asc - --format candump --lenient
  CHECKS "-DSTDOUT_REGEX=^\\(1700000000.000200\\) 1 124#01 R\n$" "-DSTDERR_REGEX=warning: skipped: expected data byte.*1 skipped")
# hilemu run --record-format: candump or blf (docs/replay.md), and only with --record; both refused
# before anything opens.
hilemu_cli_test(hilemu_run_refuses_a_record_format_recordings_are_not_written_in
  ARGS run --check --record-format asc --record ${CMAKE_CURRENT_BINARY_DIR}/never_created
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=--record-format: asc not in \\{candump,blf\\}")
hilemu_cli_test(hilemu_run_record_format_needs_record
  ARGS run --check --record-format blf
  CHECKS -DEXPECTED_EXIT=2 "-DSTDERR_REGEX=--record-format requires --record")
# A Vector ASC trace (tests/hilemu/data/vehicle.asc: vehicle.log through hilemu log convert) decodes
# like the candump log: each line as written, then the message and its signals.
hilemu_cli_test(hilemu_dbc_decode_of_an_asc_decodes_each_frame_line
  ARGS dbc decode ${vehicle} ${data}/vehicle.asc
  CHECKS "-DSTDOUT_REGEX=\n   0.000000 1  100             Rx   d 8 1F 03 85 FF 64 00 96 0F ::\nDRIVER_STEERING\\(\n    DRIVER_STEERING_CRC: 31,\n")
# A binary log (BLF) decodes as candump -l lines, one per frame: its objects without a frame (hilemu's
# APP_TEXT declarations, other buses' objects) print nothing (they printed empty lines).
hilemu_cli_test(hilemu_dbc_decode_of_a_blf_prints_one_line_per_frame
  ARGS dbc decode ${vehicle} ${can_data}/fd_and_errors.blf
  CHECKS "-DSTDOUT_REGEX=^\\(1700000000.000100\\) vcan0 123#DEADBEEF\n\\(1700000000.000250\\) vcan0 18DAF110#0102030405060708 R\n")
