# The fleet embedding example (deploy/fleet) against the Simulator.
if(TARGET cefc_fleet AND TARGET cefc_sim)
  cefc_add_test(NAME cefc_fleet_test
                SOURCES fleet_test.cpp ${PROJECT_SOURCE_DIR}/deploy/fleet/embed_example.cpp
                LIBS cefc_fleet cefc_sim LABELS unit)
  target_compile_definitions(cefc_fleet_test PRIVATE CEFC_FLEET_EXAMPLE_NO_MAIN)
endif()
