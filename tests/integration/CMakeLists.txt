# Multi-process integration tests (ctest -L integration): real processes over DDS on
# loopback, each test with its own domain id (below; 102-214 fall in Linux's ephemeral
# port range) and a timeout.

# A test binary that runs the project's executables (RUNS: cefc, cefc-agent, cefc-plant,
# cefc-netem) as real processes: each one's path as CEFC_IT_<NAME> (CEFC_IT_CEFC,
# CEFC_IT_AGENT, ...) and a build dependency, the scenarios directory as
# CEFC_IT_SCENARIOS. One process set at a time per case (RUN_SERIAL) keeps the 2-core
# machine's timing sane.
function(cefc_process_test name timeout)
  cmake_parse_arguments(PARSE_ARGV 2 T "" "" "SOURCES;LIBS;RUNS")
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} cefc_options GTest::gtest_main)
  set(defs CEFC_IT_SCENARIOS="${PROJECT_SOURCE_DIR}/scenarios")
  foreach(exe IN LISTS T_RUNS)
    string(REGEX REPLACE "^cefc-" "" short "${exe}")
    string(REPLACE "-" "_" short "${short}")  # cefc-dds-config -> CEFC_IT_DDS_CONFIG
    string(TOUPPER "${short}" short)
    list(APPEND defs CEFC_IT_${short}="$<TARGET_FILE:${exe}>")
  endforeach()
  target_compile_definitions(${name} PRIVATE ${defs})
  add_dependencies(${name} ${T_RUNS})
  gtest_discover_tests(${name} PROPERTIES LABELS integration TIMEOUT ${timeout}
                       RUN_SERIAL TRUE DISCOVERY_TIMEOUT 60)
endfunction()

# cefc-agent / cefc-plant as real processes over DDS on loopback (domains 95-97).
cefc_process_test(agent_process_test 120 SOURCES agent_process_test.cpp
                  LIBS cefc_sim cefc_io RUNS cefc-agent cefc-plant)

# cefc-netem, the TUN star router, as a real process (root + /dev/net/tun, else skip);
# ddsperf cases use domains 151-152. Serial: namespaces, timers and latency numbers.
find_package(nlohmann_json 3 REQUIRED)
add_executable(netem_router_test netem_router_test.cpp)
target_link_libraries(netem_router_test PRIVATE cefc_netem_router cefc_idl
                      nlohmann_json::nlohmann_json cefc_options GTest::gtest_main)
target_compile_definitions(netem_router_test PRIVATE CEFC_NETEM_EXE="$<TARGET_FILE:cefc-netem>")
add_dependencies(netem_router_test cefc-netem)
gtest_discover_tests(netem_router_test PROPERTIES LABELS integration TIMEOUT 60
                     RUN_SERIAL TRUE DISCOVERY_TIMEOUT 60)

# The sample-level network in the agents' receive path equals `cefc sim`'s (lockstep, bit
# for bit) and applies in wall time (realtime); domains 91-94.
cefc_process_test(agent_netem_test 120 SOURCES agent_netem_test.cpp
                  LIBS cefc_sim cefc_io RUNS cefc-agent cefc-plant)

# `cefc run` end to end: lockstep equals `cefc sim`, chains of 3/6/10 processes,
# realtime (whole: rows by period, figures, `cefc collect` gives its summary), a killed
# and restarted agent, SIGTERM/SIGINT; domains 0-9, 13, 14, 20. The test
# links cefc_runtime: the same supervisor as `cefc run`, so it signals only its own
# children.
cefc_process_test(run_distributed_test 120
                  SOURCES run_distributed_test.cpp
                  LIBS cefc_io cefc_idl RUNS cefc cefc-agent cefc-plant)

# `cefc run` with a network: lockstep with the sample-level model equals `cefc sim`
# (trajectory, true-error metrics, summary.json network counters); realtime over the
# packet router (root + /dev/net/tun, else skipped). Domains 10-19.
cefc_process_test(run_net_test 180
                  SOURCES run_net_test.cpp
                  LIBS cefc_io cefc_idl RUNS cefc cefc-agent cefc-plant cefc-netem)

# DDS sample level through the packet router (root + /dev/net/tun, else skipped):
# dds_sample_probe pub/sub (RobotState, best-effort) in two namespaces measure one-way
# sample latency under `delay 50ms` and sample loss under `loss 20%`. Domain 98.
add_executable(dds_sample_probe dds_sample_probe.cpp)
target_link_libraries(dds_sample_probe PRIVATE cefc_idl cefc_options)
add_executable(netem_dds_sample_test netem_dds_sample_test.cpp)
target_link_libraries(netem_dds_sample_test PRIVATE cefc_netem_router cefc_idl cefc_options
                      GTest::gtest_main)
target_compile_definitions(netem_dds_sample_test PRIVATE
                           CEFC_NETEM_EXE="$<TARGET_FILE:cefc-netem>"
                           DDS_SAMPLE_PROBE="$<TARGET_FILE:dds_sample_probe>")
add_dependencies(netem_dds_sample_test cefc-netem dds_sample_probe)
gtest_discover_tests(netem_dds_sample_test PROPERTIES LABELS integration TIMEOUT 120
                     RUN_SERIAL TRUE DISCOVERY_TIMEOUT 60)

# The hostile participant of the safety tests and the attack/fault tests (domains 40-43;
# agent_safety_test below: 44-47).
find_package(CLI11 REQUIRED)
add_executable(cefc_hostile_peer hostile_peer.cpp)
target_link_libraries(cefc_hostile_peer PRIVATE cefc_idl cefc_daemon CLI11::CLI11 cefc_options)
cefc_process_test(safety_test 180 SOURCES safety_test.cpp
                  LIBS cefc_io cefc_idl RUNS cefc cefc-agent cefc-plant cefc_hostile_peer)

# A stalled agent is not a silent plant: agent 1 frozen (SIGSTOP) for 0.5, 1.2 and 2 s,
# repeatedly, in two realtime runs; each exits 0 (domains 64-65).
cefc_process_test(stall_test 240 SOURCES stall_test.cpp
                  LIBS cefc_io cefc_idl RUNS cefc cefc-agent cefc-plant cefc_hostile_peer)

# DDS Security (docs/security.md): `cefc run --secure` lockstep equals `cefc sim` with a
# hostile participant without a certificate on the same domain (0 samples either way, and
# a plain run shows the probe does receive); robot 3's identity refused in robot/1; expired
# permissions refused and the re-issue accepted; robot 3's identity claiming robot 1 in
# robot/3 (cefc_hostile_peer) dropped. security_probe is the hostile or probing
# participant. Domains 90, 99, 100, 101.
add_executable(security_probe security_probe.cpp)
target_link_libraries(security_probe PRIVATE cefc_idl cefc_options)
cefc_process_test(security_test 180
                  SOURCES security_test.cpp
                  LIBS cefc_io cefc_idl cefc_security RUNS cefc cefc-agent cefc-plant security_probe
                  cefc-dds-config cefc_hostile_peer)

# Trust inside the grant (issue 16, docs/security.md): robot 3's identity commanding robot
# 1, a forged pose far ahead, a flood of 300 000 keys, a flood inside the grant, a second
# agent or plant, agents on another scenario (domains 60-69).
cefc_process_test(trust_test 300 SOURCES trust_test.cpp
                  LIBS cefc_io cefc_idl RUNS cefc cefc-agent cefc-plant cefc_hostile_peer cefc-dds-config)

# The agents' side of the attack/fault tests: forged leader state, forged stop tick,
# kill -9 of `cefc run`, kill -9 of the plant (domains 44-47).
cefc_process_test(agent_safety_test 300 SOURCES agent_safety_test.cpp
                  LIBS cefc_io cefc_idl RUNS cefc cefc-agent cefc-plant cefc_hostile_peer)

# The lockstep step's datagram budget, counted in a network namespace of its own (root;
# else skipped): a step is one round trip with the plant (docs/design.md).
add_test(NAME lockstep_datagram_budget
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lockstep_datagrams_test.sh ${CMAKE_BINARY_DIR})
set_tests_properties(lockstep_datagram_budget PROPERTIES LABELS integration SKIP_RETURN_CODE 77
                     TIMEOUT 180
                     REQUIRED_FILES "$<TARGET_FILE:cefc-agent>;$<TARGET_FILE:cefc-plant>;$<TARGET_FILE:cefc>")
