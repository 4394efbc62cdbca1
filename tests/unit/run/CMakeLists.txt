# Tests of `cefc run`'s stages without starting a process (tools/run/): the plan, the
# records, the merge, the collect and report stages, the launch record.
cefc_add_test(NAME run_merge_test SOURCES merge_test.cpp LIBS cefc_run_collect LABELS unit)
cefc_add_test(NAME run_stages_test SOURCES plan_test.cpp collect_test.cpp
  LIBS cefc_run_launch cefc_run_collect LABELS unit)
