# examples/embed: the agent library (cefc_agent, DDS-free) embedded in a foreign loop;
# built and run by ctest (label unit) so it cannot rot.
add_executable(embed_follower embed/embed_follower.cpp)
target_link_libraries(embed_follower PRIVATE cefc_agent cefc_options)
if(CEFC_BUILD_TESTS)
  add_test(NAME embed_follower_runs COMMAND embed_follower 40)
  set_tests_properties(embed_follower_runs PROPERTIES LABELS unit TIMEOUT 60
                       PASS_REGULAR_EXPRESSION "embed_follower: 2 robots, 40.0 s, worst \\|e\\| = 0\\.0")
endif()
