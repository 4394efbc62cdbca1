# cefc_fleet: the formation law as a library for a fleet manager (follower_controller);
# cefc_fleet_example: a manager embedding it (embed_example.cpp). Core only: no DDS.
add_library(cefc_fleet follower_controller.cpp)
target_include_directories(cefc_fleet PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cefc_fleet PUBLIC cefc_core PRIVATE cefc_options)

add_executable(cefc_fleet_example embed_example.cpp)
target_link_libraries(cefc_fleet_example PRIVATE cefc_fleet cefc_options)
