# cefc_agent: robot i's control loop over DDS (lockstep and realtime); cefc-agent: its main.
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)

add_library(cefc_agent agent.cpp)
target_include_directories(cefc_agent PUBLIC ${PROJECT_SOURCE_DIR})
# cefc_sim for sim/netem_network.hpp: the sample-level network the simulator uses.
# cefc_idl PUBLIC: agent.hpp includes dds/daemon_options.hpp (Mode, exit codes, options).
target_link_libraries(cefc_agent PUBLIC cefc_core cefc_idl PRIVATE cefc_sim cefc_netem cefc_io
                      spdlog::spdlog cefc_options)

add_executable(cefc-agent main.cpp)
target_link_libraries(cefc-agent PRIVATE cefc_agent cefc_io CLI11::CLI11 cefc_options)
