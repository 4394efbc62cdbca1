# The sample-level network in the simulator (sim/netem_network.hpp) and the study runner
# that sweeps it (tools/study.hpp).
cefc_add_test(NAME cefc_netsim_test SOURCES netem_network_test.cpp
              LIBS cefc_sim LABELS "unit;sim")
cefc_add_test(NAME cefc_study_test SOURCES study_test.cpp LIBS cefc_study LABELS "unit;sim")
target_compile_definitions(cefc_study_test PRIVATE
  CEFC_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios" CEFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
