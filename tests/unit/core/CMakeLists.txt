# Unit tests of cefc_core: one test file per core header, each its own target so a
# failure names the header. Hand-checked numbers, compared to 1e-12.
foreach(t laws chain_solver theorem2 swerve metrics formation saturation reference scenario
          neighbours dependencies bounds meet meet_delay)
  cefc_add_test(NAME cefc_core_${t}_test SOURCES ${t}_test.cpp LIBS cefc_core LABELS unit)
endforeach()

# The dependency scan reads core/ at test time.
target_compile_definitions(cefc_core_dependencies_test PRIVATE
                           CEFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
