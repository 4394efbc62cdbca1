# cefc_runtime: process plumbing every cefc program shares, without DDS: the exit-code
# contract and time mode, the realtime time grid, SCHED_FIFO, latency percentiles, atomic
# file writes, stop signals, the named logger, the child-process supervisor and the
# build's version and commit. cefc_runtime_stats (below) is its dependency-free part.
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3.2 REQUIRED)

# cefc_runtime_stats: percentiles and the bounded latency histograms, plain C++ with no
# dependency (no logging, no JSON): what the DDS-free agent library links.
add_library(cefc_runtime_stats percentiles.cpp latency_histogram.cpp)
target_include_directories(cefc_runtime_stats PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cefc_runtime_stats PRIVATE cefc_options)

add_library(cefc_runtime options.cpp time_grid.cpp scheduling.cpp files.cpp stop_signal.cpp
            log.cpp supervisor.cpp progress.cpp format.cpp build_info.cpp)
target_include_directories(cefc_runtime PUBLIC ${PROJECT_SOURCE_DIR})
# nlohmann::json: json_blocks.hpp is header-only and part of the API.
target_link_libraries(cefc_runtime PUBLIC cefc_runtime_stats spdlog::spdlog
                      nlohmann_json::nlohmann_json PRIVATE cefc_options)

# CEFC_GIT_COMMIT: the top-level CMakeLists.txt (also named in the Debian packages).
# Only build_info.cpp sees these, so a new commit recompiles one file.
set_source_files_properties(build_info.cpp PROPERTIES COMPILE_DEFINITIONS
  "CEFC_GIT_COMMIT=\"${CEFC_GIT_COMMIT}\";CEFC_VERSION=\"${PROJECT_VERSION}\"")
