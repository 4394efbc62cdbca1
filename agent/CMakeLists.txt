# cefc_agent: one robot's control logic as a DDS-free library (neighbour tracker, chain
#   follower, lockstep driver, realtime loop, transport and sink interfaces, in-memory
#   transport). Links cefc_core, cefc_netem and cefc_runtime_stats only.
# The daemon over DDS (cefc_agent_dds, cefc-agent) is agent_dds/.
# cefc_samples: agent/samples.hpp, the message set (header only; idl/ maps it to the wire).
add_library(cefc_samples INTERFACE)
target_include_directories(cefc_samples INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                           $<INSTALL_INTERFACE:include>)
target_link_libraries(cefc_samples INTERFACE cefc_core)

add_library(cefc_agent neighbour_tracker.cpp chain_follower.cpp follower.cpp loop_shell.cpp lockstep_driver.cpp
            realtime_loop.cpp in_memory_transport.cpp transport.cpp)
target_include_directories(cefc_agent PUBLIC ${PROJECT_SOURCE_DIR})
# Its real dependencies only (no spdlog, no JSON): cefc_runtime_stats is the bounded
# latency histogram of the summary; the network emulator (cefc_netem) is used inside
# neighbour_tracker.cpp only, not part of the interface.
target_link_libraries(cefc_agent PUBLIC cefc_core cefc_samples cefc_runtime_stats Threads::Threads
                      PRIVATE cefc_netem cefc_options)
