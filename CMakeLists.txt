cmake_minimum_required(VERSION 3.22)
project(cefc VERSION 0.2.0 LANGUAGES C CXX)

# Multiarch libdir for every install prefix (GNUInstallDirs picks it only for /usr),
# decided before any package config can include GNUInstallDirs and cache "lib".
if(NOT DEFINED CMAKE_INSTALL_LIBDIR AND CMAKE_LIBRARY_ARCHITECTURE)
  set(CMAKE_INSTALL_LIBDIR lib/${CMAKE_LIBRARY_ARCHITECTURE} CACHE PATH "object code libraries")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(CEFC_WERROR "Treat warnings as errors (CI)" OFF)
option(CEFC_BUILD_TESTS "Build tests" ON)
option(CEFC_BUILD_BENCH "Build benchmarks" ON)

# Sanitizers for every target of the project (docs/testing.md): a comma list of
# address, undefined, leak, thread ("address,undefined" or "thread"; thread excludes
# address and leak). Any finding ends the process (-fno-sanitize-recover=all). Code with
# GCC target_clones (an ifunc resolver, which runs while the program is relocated,
# before the TSan runtime is up) is built without TSan: its sources add
# ${CEFC_UNSANITIZED_OPTIONS} to their COMPILE_OPTIONS.
set(CEFC_SANITIZE "" CACHE STRING "Sanitizers for every target: address,undefined | thread | empty (none)")
set(CEFC_UNSANITIZED_OPTIONS "")
if(CEFC_SANITIZE)
  string(REPLACE "," ";" _san "${CEFC_SANITIZE}")
  foreach(s IN LISTS _san)
    if(NOT s MATCHES "^(address|undefined|leak|thread)$")
      message(FATAL_ERROR "CEFC_SANITIZE: '${s}' is not a sanitizer cefc builds with; "
                          "allowed: address, undefined, leak, thread (comma-separated)")
    endif()
  endforeach()
  if("thread" IN_LIST _san AND ("address" IN_LIST _san OR "leak" IN_LIST _san))
    message(FATAL_ERROR "CEFC_SANITIZE=${CEFC_SANITIZE}: thread cannot be combined with address or leak")
  endif()
  add_compile_options(-fsanitize=${CEFC_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=${CEFC_SANITIZE})
  if("thread" IN_LIST _san)
    set(CEFC_UNSANITIZED_OPTIONS "-fno-sanitize=thread")
  endif()
endif()

# One warning set for every target of the project. Floating-point contraction is
# off so that the in-process simulator and the distributed agents, compiled in
# different translation units, produce bit-identical results (the lockstep test).
add_library(cefc_options INTERFACE)
target_compile_options(cefc_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  -ffp-contract=off $<$<BOOL:${CEFC_WERROR}>:-Werror>)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

enable_testing()

# The commit recorded in every summary.json and --version (runtime/build_info.cpp): taken when CMake configures, so a build
# after new commits without re-configuring reports the configure-time commit.
execute_process(COMMAND git rev-parse HEAD
                WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE CEFC_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE _cefc_git_rc ERROR_QUIET)
if(NOT _cefc_git_rc EQUAL 0 OR CEFC_GIT_COMMIT STREQUAL "")
  set(CEFC_GIT_COMMIT unknown)
endif()
set(CEFC_PY /usr/bin/python3 CACHE FILEPATH "Python with matplotlib (Debian's)")

# The project's folders, in dependency order.
set(CEFC_SOURCE_FOLDERS core runtime cli io netem sim dds daemon security idl agent agent_dds plant tools)

# Folders are added when present, so each component owns its own CMakeLists.
foreach(dir ${CEFC_SOURCE_FOLDERS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
# What `cmake --install` and `make package` ship, and the cefc:: names (cmake/install.cmake).
include(cmake/install.cmake)
add_subdirectory(examples)
if(CEFC_BUILD_TESTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/CMakeLists.txt)
  add_subdirectory(tests)
endif()
if(CEFC_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
