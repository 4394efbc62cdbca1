# cefc_plant: the robots' kinematics, poses, robot 0's reference role and the lockstep
# clock; cefc-plant: its main.
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)

# cefc_plant_guard: the DDS-free command guard (clamps, tick window, watchdog).
add_library(cefc_plant_guard command_guard.cpp)
target_include_directories(cefc_plant_guard PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cefc_plant_guard PUBLIC cefc_core PRIVATE cefc_options)

add_library(cefc_plant plant.cpp node.cpp command_intake.cpp loops.cpp report.cpp)
target_include_directories(cefc_plant PUBLIC ${PROJECT_SOURCE_DIR})
# cefc_daemon PUBLIC: plant.hpp includes daemon/options.hpp (Mode, exit codes, options).
target_link_libraries(cefc_plant PUBLIC cefc_core cefc_idl cefc_daemon PRIVATE cefc_plant_guard cefc_io
                      spdlog::spdlog cefc_options)

add_executable(cefc-plant main.cpp)
target_link_libraries(cefc-plant PRIVATE cefc_plant cefc_io cefc_cli cefc_options)
