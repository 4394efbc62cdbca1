# examples/: the follower embedded the way a fleet embeds it, as a CMake project of its
# own on find_package(cefc CONFIG). Built two ways:
#   - inside cefc's build (the top-level CMakeLists.txt adds this folder; the cefc::
#     names are the build tree's ALIAS targets, cmake/install.cmake), and run by ctest;
#   - on its own against an installed prefix:
#       cmake -S examples -B B -DCMAKE_PREFIX_PATH=PREFIX && cmake --build B && ctest --test-dir B
#     (tests/deploy/package_test.sh does this after `cmake --install`).
# Every example is a ctest that passes on its exit code alone.
cmake_minimum_required(VERSION 3.22)
project(cefc_examples LANGUAGES CXX)
if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  find_package(cefc 0.2 CONFIG REQUIRED)
  enable_testing()
  set(_cefc_examples_tests ON)
else()
  set(_cefc_examples_tests ${CEFC_BUILD_TESTS})
  # The installed spelling "cefc/<lib>/x.hpp" in the build tree (cmake/install.cmake).
  include_directories(${CEFC_BUILD_INCLUDE_DIR})
endif()

# 1. one_robot: one agent::Follower in a host loop (the host's clock and drive, robot 0
#    from the reference); links the DDS-free follower only.
# 2. udp_fleet: one process per robot (run_fleet.sh starts 3), states over plain UDP on
#    127.0.0.1, faster than real time (--speed).
# 3. embed_follower: every robot of the paper's scenario in one host loop, on the agent
#    library's in-memory bus.
# Each exits 0 only when its robots end within the paper's 5 cm.
foreach(ex one_robot/one_robot udp_fleet/udp_fleet embed/embed_follower)
  get_filename_component(name ${ex} NAME)
  add_executable(${name} ${ex}.cpp)
  target_link_libraries(${name} PRIVATE cefc::agent)
  if(TARGET cefc_options)  # in cefc's own build: its warning set (-Werror in CI)
    target_link_libraries(${name} PRIVATE cefc_options)
  endif()
endforeach()
if(_cefc_examples_tests)
  add_test(NAME example_one_robot COMMAND one_robot 60)
  add_test(NAME example_udp_fleet
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/udp_fleet/run_fleet.sh $<TARGET_FILE:udp_fleet> 3 5 60)
  add_test(NAME embed_follower_runs COMMAND embed_follower 40)
  # The verdict can be the other one: 1 s is too short to form, and the example says so
  # with exit 1 exactly (not any failure: WILL_FAIL would pass a crash).
  add_test(NAME embed_follower_reports_not_formed
           COMMAND sh -c "\"$0\" 1; test $? -eq 1" $<TARGET_FILE:embed_follower>)
  set_tests_properties(example_one_robot example_udp_fleet embed_follower_runs
                       embed_follower_reports_not_formed PROPERTIES LABELS unit TIMEOUT 120)
endif()
