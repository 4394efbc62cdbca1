# cefc-netem: the userspace TUN star router (Linux only, root to run `up`).
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_library(cefc_netem_router STATIC topology.cpp netns.cpp router.cpp)
target_include_directories(cefc_netem_router PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cefc_netem_router PUBLIC cefc_netem PRIVATE cefc_runtime nlohmann_json::nlohmann_json
                      cefc_options)

add_executable(cefc-netem main.cpp)
target_link_libraries(cefc-netem PRIVATE cefc_netem_router spdlog::spdlog cefc_cli
                      cefc_options)
