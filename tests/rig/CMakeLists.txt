# The test rig itself (tests/rig/ssh_rig.sh, shared by the tests of deploy/ that need
# hosts over real ssh): root only, else skipped (77).
add_test(NAME rig_ssh COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/ssh_rig_test.sh)
set_tests_properties(rig_ssh PROPERTIES LABELS "integration;deploy" SKIP_RETURN_CODE 77
                     TIMEOUT 120)
