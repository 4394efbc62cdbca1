# cefc_cli: what every program's command line shares (cli/program.hpp): its name, --version,
# every default shown, exit codes at the foot of --help, one-line parse errors that point
# to the right --help.
find_package(CLI11 REQUIRED)

add_library(cefc_cli program.cpp)
target_include_directories(cefc_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cefc_cli PUBLIC CLI11::CLI11 PRIVATE cefc_runtime cefc_options)
