# The `cefc` executable end to end, through a shell script per case (each well under
# 10 s). Needs the cefc target (tools/).
if(TARGET cefc)
  foreach(case sim_outputs sim_errors sim_interrupt sim_figures)
    add_test(NAME cli.${case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh ${case} $<TARGET_FILE:cefc>
                     ${PROJECT_SOURCE_DIR}/scenarios)
    set_tests_properties(cli.${case} PROPERTIES LABELS "cli;unit" TIMEOUT 60)
  endforeach()
endif()
