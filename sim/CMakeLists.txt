# cefc_sim: the whole chain in one process, with the lockstep semantics; netem_network
# is the simulator's sample-level network (on netem::LinkReceiver, which the agents'
# trackers use too). cefc_agent (DDS-free): the one-robot step of the networked path.
add_library(cefc_sim simulator.cpp delayed_kernel.cpp netem_network.cpp)
target_link_libraries(cefc_sim PUBLIC cefc_core cefc_netem cefc_agent PRIVATE cefc_options)
# The vectorised fast path (delayed_kernel.hpp), bit-identical to core::compute_law:
# -ffp-contract=off (from cefc_options) is required; -fno-math-errno lets sqrt vectorise
# (no errno branch, the same correctly rounded root); -fno-trapping-math lets GCC compute
# both sides of a select (if-conversion), which changes no value, only which IEEE flags
# get raised (nothing reads them; it is Clang's default). Its target_clones resolver
# cannot run under TSan (CEFC_UNSANITIZED_OPTIONS, top-level CMakeLists.txt).
set(_kernel_options -fno-math-errno -fno-trapping-math ${CEFC_UNSANITIZED_OPTIONS})
set_source_files_properties(delayed_kernel.cpp PROPERTIES COMPILE_OPTIONS "${_kernel_options}")
