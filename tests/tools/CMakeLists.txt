# Tests of the scripts in tools/ and of the installation. Label `vm`: they boot tools/vcan-vm's VM
# themselves (when this kernel lacks vcan), so tools/test runs them on the host, never inside the VM.
add_test(NAME vcan_vm_works_from_a_folder_under_tmp
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vcan_vm_from_tmp_test.sh ${PROJECT_SOURCE_DIR}/tools/vcan-vm)
set_tests_properties(vcan_vm_works_from_a_folder_under_tmp PROPERTIES LABELS vm TIMEOUT 180)

# Installation (label unit): cmake --install into a fresh prefix, moved, and run from there; the
# Debian package through CPack. Needs the built hilemu (the install step copies it).
add_test(NAME hilemu_installs_and_finds_its_data_relative_to_itself
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DCPACK=${CMAKE_CPACK_COMMAND} -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(hilemu_installs_and_finds_its_data_relative_to_itself PROPERTIES LABELS unit TIMEOUT 120)

# tools/fuzz --help (label unit): the leading comment block, whatever its length, and nothing of the
# script after it (it once printed a fixed line range that ended in `set -euo pipefail`).
add_test(NAME fuzz_help_prints_the_usage_comment_and_nothing_else
         COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${PROJECT_SOURCE_DIR}/tools/fuzz|--help"
                 "-DSTDOUT_REGEX=^Builds the libFuzzer targets.*\nUsage: tools/fuzz .*replay_tick_fuzzer.*the machine's cores are shared\\)\\.\n$"
                 -DEMPTY_STDERR=ON -P ${PROJECT_SOURCE_DIR}/tests/hilemu/expect_output.cmake)
set_tests_properties(fuzz_help_prints_the_usage_comment_and_nothing_else PROPERTIES LABELS unit)

# The example ESC of tools/example_ecu.py (label unit, no bus): the offline stand-in's algorithm and
# figures (read from emulator/manoeuvres/stability_control.hpp), the outer front wheel braked on a spin.
# A unittest module, so `/usr/bin/python3 -m pytest` runs it too where pytest is installed.
add_test(NAME example_esc_brakes_the_outer_front_wheel_and_matches_the_offline_stand_in
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/example_esc_test.py)
set_tests_properties(example_esc_brakes_the_outer_front_wheel_and_matches_the_offline_stand_in PROPERTIES LABELS unit TIMEOUT 60)

# tools/plot on an fmvss126 directory (label unit, no bus): runs `hilemu scenario fmvss126` on semar_t to
# a temporary directory, plots two runs, and checks the PNGs and that every criterion mark (BOS, COS,
# COS + 1.000/1.750 s, the yaw peak, the 35 %/20 % limits, BOS + 1.07 s, the displacement requirement)
# sits at the instant and value of hilemu's sine_with_dwell.csv.
add_test(NAME plot_marks_the_fmvss126_criteria_where_hilemus_analysis_found_them
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/fmvss126_plot_test.py $<TARGET_FILE:hilemu>)
set_tests_properties(plot_marks_the_fmvss126_criteria_where_hilemus_analysis_found_them PROPERTIES LABELS unit TIMEOUT 120)

# The plausibility checks of tools/example_ecu.py (label unit, python-can's in-process `virtual` bus, no
# kernel): alive counter (frozen, skipping), CRC, timeout, stuck wheel-speed sensor, each into the latched
# safe state with its reason exactly when its debounce qualifies it, never on good traffic; ESC_STATUS and
# the cycles as the DBC has them.
add_test(NAME example_ecu_checks_enter_the_safe_state_on_each_fault_after_its_debounce_and_never_on_good_traffic
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/example_ecu_checks_test.py)
set_tests_properties(example_ecu_checks_enter_the_safe_state_on_each_fault_after_its_debounce_and_never_on_good_traffic
                     PROPERTIES LABELS unit TIMEOUT 60)
# tools/hilemu_ctl.py, the Python client of the live control API, against a stand-in endpoint
# (label unit; the real endpoint: tests/hilemu/control_test.cpp).
add_test(NAME hilemu_ctl_python_client_speaks_the_protocol
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/hilemu_ctl_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(hilemu_ctl_python_client_speaks_the_protocol PROPERTIES LABELS unit TIMEOUT 60)
