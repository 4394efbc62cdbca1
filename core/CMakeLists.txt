# cefc_core: the method itself. Eigen only: no DDS, no logging, no file formats.
add_library(cefc_core
  formation.cpp laws.cpp reference.cpp chain_solver.cpp swerve.cpp metrics.cpp scenario.cpp scenario_schema.cpp
  bounds.cpp presets.cpp)
target_include_directories(cefc_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cefc_core PUBLIC Eigen3::Eigen PRIVATE cefc_options)
target_compile_options(cefc_core PUBLIC -ffp-contract=off)
