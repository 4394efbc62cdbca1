# cefc_netem: the impairment model (Linux netem semantics), its spec parser and the
# sample-level delivery queue and the lockstep link receiver (link_receiver.hpp). No DDS; core only for the shared time conventions.
add_library(cefc_netem spec.cpp dist_tables.cpp link_model.cpp network.cpp link_receiver.cpp)
target_include_directories(cefc_netem PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cefc_netem PUBLIC cefc_core PRIVATE cefc_options)
add_subdirectory(router)
