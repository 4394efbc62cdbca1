# cefc: the user front end. main.cpp registers one subcommand per cmd_<name>.cpp.
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)

# The study runner (cefc study), a library so its tests need not link the front end.
add_library(cefc_study study.cpp stop_signal.cpp)
target_link_libraries(cefc_study PUBLIC cefc_io cefc_sim PRIVATE yaml-cpp cefc_options)

add_executable(cefc main.cpp cmd_study.cpp cmd_sim.cpp cmd_run.cpp process.cpp
  cmd_reproduce.cpp reproduce.cpp)
target_link_libraries(cefc PRIVATE cefc_study cefc_io cefc_sim cefc_dds CLI11::CLI11 cefc_options)
