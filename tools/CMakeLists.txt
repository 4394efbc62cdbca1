# cefc: the user front end. main.cpp registers one subcommand per cmd_<name>.cpp.
find_package(CLI11 REQUIRED)

add_executable(cefc main.cpp stop_signal.cpp cmd_sim.cpp cmd_run.cpp process.cpp)
target_link_libraries(cefc PRIVATE cefc_io cefc_sim cefc_dds CLI11::CLI11 cefc_options)
