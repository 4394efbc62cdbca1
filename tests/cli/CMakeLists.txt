# The `cefc` executable end to end, through a shell script per case (each well under
# 10 s). Needs the cefc target (tools/).
if(TARGET cefc)
  foreach(case sim_outputs sim_errors sim_interrupt sim_figures bad_input truth)
    add_test(NAME cli.${case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh ${case} $<TARGET_FILE:cefc>
                     ${PROJECT_SOURCE_DIR}/scenarios $<TARGET_FILE:cefc-agent> $<TARGET_FILE:cefc-plant>)
    set_tests_properties(cli.${case} PROPERTIES LABELS "cli;unit" TIMEOUT 60)
  endforeach()
  # Studies across machines: --shard K/N and `cefc study merge` (the distributed case
  # starts lockstep runs: cefc-agent and cefc-plant).
  add_test(NAME cli.study_shard
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/study_shard_test.sh $<TARGET_FILE:cefc>
                   ${PROJECT_SOURCE_DIR}/scenarios)
  set_tests_properties(cli.study_shard PROPERTIES LABELS "cli;unit" TIMEOUT 120
                       REQUIRED_FILES "$<TARGET_FILE:cefc-agent>;$<TARGET_FILE:cefc-plant>")
  # Bounded, seeded mutations of scenarios, netem specs and study files: never a signal
  # or a hang; exit 0 (results written) or 2 with one `cefc:` line.
  add_test(NAME cli.fuzz
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_test.py $<TARGET_FILE:cefc>
                   ${PROJECT_SOURCE_DIR} --seed 1 --cases 300 --budget-s 60)
  set_tests_properties(cli.fuzz PROPERTIES LABELS "cli;unit" TIMEOUT 180)
endif()

# Every program's command line (cli/program.hpp): unknown words, bare commands, --version,
# exit codes and defaults in --help, errors that name the program, several mistakes at once.
if(TARGET cefc AND TARGET cefc-agent AND TARGET cefc-plant AND TARGET cefc-netem AND TARGET cefc-dds-config)
  set(_programs $<TARGET_FILE:cefc> $<TARGET_FILE:cefc-agent> $<TARGET_FILE:cefc-plant>
                $<TARGET_FILE:cefc-netem> $<TARGET_FILE:cefc-dds-config>)
  foreach(case unknown_word bare_command version help daemon_errors mistakes dds_config layers)
    add_test(NAME cli.programs.${case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/programs_test.sh ${case} ${_programs} ${PROJECT_SOURCE_DIR})
    set_tests_properties(cli.programs.${case} PROPERTIES LABELS "cli;unit" TIMEOUT 60)
  endforeach()
  # docs/reference/cli.md is the programs' --help (tests/cli/cli_reference.sh); this fails
  # when it is not current. Regenerate: CEFC_REGENERATE_DOCS=1 ctest --test-dir build -R cli.reference
  add_test(NAME cli.reference
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reference_test.sh ${PROJECT_SOURCE_DIR}/docs/reference/cli.md
                   ${_programs})
  set_tests_properties(cli.reference PROPERTIES LABELS "cli;unit" TIMEOUT 60)
endif()
