# cefc_dds: the typed RAII C++ layer over Cyclone's C API, the project's one Cyclone
# config generator (and its executable cefc-dds-config for deploy scripts), and what the
# two DDS daemons share (options, default config, QoS profiles). No wire types here:
# those and the core <-> wire adapter are idl/'s.
find_package(CycloneDDS 0.10 REQUIRED)

add_library(cefc_dds dds.cpp qos.cpp config.cpp daemon_options.cpp listener.cpp)
target_include_directories(cefc_dds PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cefc_dds PUBLIC CycloneDDS::ddsc cefc_runtime PRIVATE cefc_options)

add_executable(cefc-dds-config config_main.cpp)
# cefc_security (security/, added after dds/) knows the keystore layout for --keystore.
target_link_libraries(cefc-dds-config PRIVATE cefc_dds cefc_security cefc_options)
