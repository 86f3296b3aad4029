# Tests of the scripts in tools/. Label `vm`: they boot tools/vcan-vm's VM themselves (when this kernel
# lacks vcan), so tools/test runs them on the host, never inside the VM.
add_test(NAME vcan_vm_works_from_a_folder_under_tmp
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vcan_vm_from_tmp_test.sh ${PROJECT_SOURCE_DIR}/tools/vcan-vm)
set_tests_properties(vcan_vm_works_from_a_folder_under_tmp PROPERTIES LABELS vm TIMEOUT 180)
