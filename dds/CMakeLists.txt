# cefc_dds: the typed RAII C++ layer over Cyclone's C API and the project's one Cyclone
# config generator (its executable, cefc-dds-config, is tools/'s). No wire types here:
# those and the core <-> wire adapter are idl/'s; what the two daemons share is daemon/'s.
find_package(CycloneDDS 0.10 REQUIRED)

add_library(cefc_dds dds.cpp qos.cpp config.cpp listener.cpp admission.cpp)
target_include_directories(cefc_dds PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cefc_dds PUBLIC CycloneDDS::ddsc cefc_runtime PRIVATE cefc_options)
