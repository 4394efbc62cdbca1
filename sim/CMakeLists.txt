# cefc_sim: the whole chain in one process, with the lockstep semantics; netem_network
# is the sample-level network the simulator and the agents' receive paths share.
add_library(cefc_sim simulator.cpp netem_network.cpp)
target_link_libraries(cefc_sim PUBLIC cefc_core cefc_netem PRIVATE cefc_options)
