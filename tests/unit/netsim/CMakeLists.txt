# The sample-level network in the simulator (sim/netem_network.hpp).
cefc_add_test(NAME cefc_netsim_test SOURCES netem_network_test.cpp
              LIBS cefc_sim LABELS "unit;sim")
