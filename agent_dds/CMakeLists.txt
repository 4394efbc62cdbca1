# cefc_agent_dds: the cefc-agent daemon's side of the agent library: the DDS transport
#   (agent_dds/dds_transport.hpp), the file sink and run_agent; cefc-agent its thin main
#   (CLI). Namespace cefc::agent_dds. Depends on agent/ (the DDS-free library), idl/
#   (the wire), io/ and runtime/; nothing below it depends on it.
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
add_library(cefc_agent_dds agent.cpp dds_transport.cpp file_sink.cpp)
target_include_directories(cefc_agent_dds PUBLIC ${PROJECT_SOURCE_DIR})
# cefc_daemon PUBLIC: agent.hpp includes daemon/options.hpp (Mode, exit codes, options).
target_link_libraries(cefc_agent_dds PUBLIC cefc_agent cefc_core cefc_idl cefc_daemon PRIVATE cefc_netem
                      cefc_io cefc_runtime spdlog::spdlog cefc_options)

add_executable(cefc-agent main.cpp)
target_link_libraries(cefc-agent PRIVATE cefc_agent_dds cefc_io cefc_cli cefc_options)
