# Unit tests of the agent library without DDS (cefc_agent only; the lockstep case also
# links cefc_sim, itself DDS-free, to compare with the simulator). dependencies_test
# checks that no DDS library is mapped into these processes and that cefc_agent's
# sources include nothing of DDS, spdlog or the daemon.
foreach(t tracker follower host_follower lockstep realtime safety fallback stall)
  cefc_add_test(NAME cefc_agent_${t}_test SOURCES ${t}_test.cpp dependencies_check.cpp
                LIBS cefc_agent cefc_sim LABELS unit)
  target_compile_definitions(cefc_agent_${t}_test PRIVATE CEFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Every linked library is loaded (as under -fsanitize, where gcc drops --as-needed), so
  # the no-DDS check proves the link dependencies, not the linker's pruning.
  target_link_options(cefc_agent_${t}_test PRIVATE -Wl,--no-as-needed)
endforeach()
