# The `cefc` executable end to end, through a shell script per case (each well under
# 10 s). Needs the cefc target (tools/).
if(TARGET cefc)
  foreach(case sim_outputs sim_errors sim_interrupt sim_figures bad_input truth)
    add_test(NAME cli.${case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh ${case} $<TARGET_FILE:cefc>
                     ${PROJECT_SOURCE_DIR}/scenarios $<TARGET_FILE:cefc-agent> $<TARGET_FILE:cefc-plant>)
    set_tests_properties(cli.${case} PROPERTIES LABELS "cli;unit" TIMEOUT 60)
  endforeach()
  # Bounded, seeded mutations of scenarios, netem specs and study files: never a signal
  # or a hang; exit 0 (results written) or 2 with one `cefc:` line.
  add_test(NAME cli.fuzz
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_test.py $<TARGET_FILE:cefc>
                   ${PROJECT_SOURCE_DIR} --seed 1 --cases 300 --budget-s 60)
  set_tests_properties(cli.fuzz PROPERTIES LABELS "cli;unit" TIMEOUT 180)
endif()
