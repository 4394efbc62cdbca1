# Tests of idl/: config generator, adapter, and the DDS layer over loopback. Every
# participant runs on make_config_xml pinned to 127.0.0.1, multicast off, and each
# test case has its own domain id in 215-229 (ports 61150+, above Linux's default
# ephemeral range 32768-60999, and away from other folders' tests).
cefc_add_test(NAME idl_config_test SOURCES config_test.cpp LIBS cefc_dds LABELS unit)
cefc_add_test(NAME idl_adapter_test SOURCES adapter_test.cpp LIBS cefc_dds cefc_idl LABELS unit)

# A second process for the loopback tests (real discovery over the generated config).
add_executable(idl_dds_peer dds_peer.cpp)
target_link_libraries(idl_dds_peer PRIVATE cefc_dds cefc_options)

cefc_add_test(NAME idl_dds_test SOURCES dds_test.cpp LIBS cefc_dds cefc_idl Threads::Threads
              LABELS unit)
target_compile_definitions(idl_dds_test PRIVATE CEFC_IDL_DDS_PEER="$<TARGET_FILE:idl_dds_peer>")
add_dependencies(idl_dds_test idl_dds_peer)
