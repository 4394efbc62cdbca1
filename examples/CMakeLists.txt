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

# embed_follower: every robot of the paper's scenario in one host loop, on the agent
# library's in-memory bus; exits 0 when the formation error ends below 5 cm.
add_executable(embed_follower embed/embed_follower.cpp)
target_link_libraries(embed_follower PRIVATE cefc::agent)

if(TARGET cefc_options)  # in cefc's own build: its warning set (-Werror in CI)
  target_link_libraries(embed_follower PRIVATE cefc_options)
endif()
if(_cefc_examples_tests)
  add_test(NAME embed_follower_runs COMMAND embed_follower 40)
  set_tests_properties(embed_follower_runs PROPERTIES LABELS unit TIMEOUT 60)
endif()
