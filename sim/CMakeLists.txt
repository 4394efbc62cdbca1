# cefc_sim: the whole chain in one process, with the lockstep semantics.
add_library(cefc_sim simulator.cpp)
target_link_libraries(cefc_sim PUBLIC cefc_core PRIVATE cefc_options)
