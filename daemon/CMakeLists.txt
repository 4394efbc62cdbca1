# cefc_daemon: what the two DDS daemons, cefc-agent and cefc-plant, share: their common
# options (validated), their default Cyclone config, the QoS profiles of their topics
# (options.hpp), and their common command-line options (cli.hpp, header-only).
add_library(cefc_daemon options.cpp)
target_include_directories(cefc_daemon PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cefc_daemon PUBLIC cefc_dds cefc_runtime PRIVATE cefc_options)
