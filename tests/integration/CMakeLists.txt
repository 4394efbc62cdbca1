# Multi-process integration tests (ctest -L integration): real processes over DDS on
# loopback, each test with its own domain id in 100-149 and a timeout.

# cefc-agent / cefc-plant as real processes over DDS on loopback (domains 101-109).
add_executable(agent_process_test agent_process_test.cpp)
target_link_libraries(agent_process_test PRIVATE cefc_sim cefc_io cefc_options GTest::gtest_main)
target_compile_definitions(agent_process_test PRIVATE
  CEFC_AGENT_EXE="$<TARGET_FILE:cefc-agent>" CEFC_PLANT_EXE="$<TARGET_FILE:cefc-plant>"
  CEFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(agent_process_test cefc-agent cefc-plant)
# One process set at a time per case; RUN_SERIAL keeps the 2-core machine's timing sane.
gtest_discover_tests(agent_process_test PROPERTIES LABELS integration TIMEOUT 120
                     RUN_SERIAL TRUE DISCOVERY_TIMEOUT 60)

# cefc-netem, the TUN star router, as a real process (root + /dev/net/tun, else skip);
# ddsperf cases use domains 151-152. Serial: namespaces, timers and latency numbers.
find_package(nlohmann_json 3 REQUIRED)
add_executable(netem_router_test netem_router_test.cpp)
target_link_libraries(netem_router_test PRIVATE cefc_netem_router cefc_dds
                      nlohmann_json::nlohmann_json cefc_options GTest::gtest_main)
target_compile_definitions(netem_router_test PRIVATE CEFC_NETEM_EXE="$<TARGET_FILE:cefc-netem>")
add_dependencies(netem_router_test cefc-netem)
gtest_discover_tests(netem_router_test PROPERTIES LABELS integration TIMEOUT 60
                     RUN_SERIAL TRUE DISCOVERY_TIMEOUT 60)

# The sample-level network in the agents' receive path equals `cefc sim`'s (lockstep, bit
# for bit) and applies in wall time (realtime); domains 91-94.
add_executable(agent_netem_test agent_netem_test.cpp)
target_link_libraries(agent_netem_test PRIVATE cefc_sim cefc_io cefc_options GTest::gtest_main)
target_compile_definitions(agent_netem_test PRIVATE
  CEFC_AGENT_EXE="$<TARGET_FILE:cefc-agent>" CEFC_PLANT_EXE="$<TARGET_FILE:cefc-plant>"
  CEFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(agent_netem_test cefc-agent cefc-plant)
gtest_discover_tests(agent_netem_test PROPERTIES LABELS integration TIMEOUT 120
                     RUN_SERIAL TRUE DISCOVERY_TIMEOUT 60)

# `cefc run` end to end: lockstep equals `cefc sim`, chains of 3/6/10 processes,
# realtime, a killed and restarted agent, SIGTERM/SIGINT; domains 160-169. The test
# links tools/process.cpp: the same supervisor as `cefc run`, so it signals only its own
# children.
add_executable(run_distributed_test run_distributed_test.cpp ${PROJECT_SOURCE_DIR}/tools/process.cpp)
target_link_libraries(run_distributed_test PRIVATE cefc_io cefc_dds cefc_options GTest::gtest_main)
target_compile_definitions(run_distributed_test PRIVATE
  CEFC_IT_CEFC="$<TARGET_FILE:cefc>" CEFC_IT_AGENT="$<TARGET_FILE:cefc-agent>"
  CEFC_IT_PLANT="$<TARGET_FILE:cefc-plant>" CEFC_IT_SCENARIOS="${PROJECT_SOURCE_DIR}/scenarios")
add_dependencies(run_distributed_test cefc cefc-agent cefc-plant)
gtest_discover_tests(run_distributed_test PROPERTIES LABELS integration TIMEOUT 120
                     RUN_SERIAL TRUE DISCOVERY_TIMEOUT 60)

# `cefc run` with a network: lockstep with the sample-level model equals `cefc sim`
# (trajectory, true-error metrics, summary.json network counters); realtime over the
# packet router (root + /dev/net/tun, else skipped). Domains 10-19.
add_executable(run_net_test run_net_test.cpp ${PROJECT_SOURCE_DIR}/tools/process.cpp)
target_link_libraries(run_net_test PRIVATE cefc_io cefc_dds cefc_options GTest::gtest_main)
target_compile_definitions(run_net_test PRIVATE
  CEFC_IT_CEFC="$<TARGET_FILE:cefc>" CEFC_IT_AGENT="$<TARGET_FILE:cefc-agent>"
  CEFC_IT_PLANT="$<TARGET_FILE:cefc-plant>" CEFC_IT_SCENARIOS="${PROJECT_SOURCE_DIR}/scenarios"
  CEFC_IT_NETEM="$<TARGET_FILE:cefc-netem>")
add_dependencies(run_net_test cefc cefc-agent cefc-plant cefc-netem)
gtest_discover_tests(run_net_test PROPERTIES LABELS integration TIMEOUT 180
                     RUN_SERIAL TRUE DISCOVERY_TIMEOUT 60)
