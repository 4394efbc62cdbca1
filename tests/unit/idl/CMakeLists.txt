# Tests of idl/: config generator, adapter, and the DDS layer over loopback. Every
# participant runs on make_config_xml pinned to 127.0.0.1, multicast off, and each
# test case has its own domain id in 215-229 (ports 61150+, above Linux's default
# ephemeral range 32768-60999, and away from other folders' tests).
cefc_add_test(NAME idl_config_test SOURCES config_test.cpp LIBS cefc_dds LABELS unit)
cefc_add_test(NAME idl_adapter_test SOURCES adapter_test.cpp LIBS cefc_idl cefc_idl_types LABELS unit)

# A second process for the loopback tests (real discovery over the generated config).
add_executable(idl_dds_peer dds_peer.cpp)
target_link_libraries(idl_dds_peer PRIVATE cefc_idl cefc_options)

cefc_add_test(NAME idl_dds_test SOURCES dds_test.cpp LIBS cefc_idl cefc_idl_types cefc_daemon Threads::Threads
              LABELS unit)
target_compile_definitions(idl_dds_test PRIVATE CEFC_IDL_DDS_PEER="$<TARGET_FILE:idl_dds_peer>")
add_dependencies(idl_dds_test idl_dds_peer)

# The deploy scripts' entry point: cefc-dds-config prints the same generated XML (exit 0),
# and refuses a domain id out of range (exit 2, naming the option).
set(_expect ${PROJECT_SOURCE_DIR}/tests/expect_exit.sh)
add_test(NAME idl_cli_config_prints_loopback_xml
         COMMAND ${_expect} 0 -m "Domain Id=\"229\"" -m "address=\"127\\.0\\.0\\.1\""
                 -m "<AllowMulticast>false" -m "<MaxAutoParticipantIndex>34<"
                 -m "<Peer Address=\"127\\.0\\.0\\.1\"/>" -m "<Tag>cli</Tag>"
                 -- $<TARGET_FILE:cefc-dds-config> --domain 229 --participants 30 --tag cli)
add_test(NAME idl_cli_config_rejects_bad_domain
         COMMAND ${_expect} 2 -m "domain" -- $<TARGET_FILE:cefc-dds-config> --domain 231)
set_tests_properties(idl_cli_config_prints_loopback_xml idl_cli_config_rejects_bad_domain
                     PROPERTIES LABELS unit)

# Readiness over DDS (idl/ready.hpp), domain 228.
cefc_add_test(NAME idl_ready_test SOURCES ready_test.cpp LIBS cefc_idl Threads::Threads LABELS unit)

# A reader's admission (dds/admission.hpp): pinned writers, foreign ids; domain 229.
cefc_add_test(NAME idl_admission_test SOURCES admission_test.cpp LIBS cefc_idl Threads::Threads LABELS unit)
