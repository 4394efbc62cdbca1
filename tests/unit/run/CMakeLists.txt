# Tests of `cefc run`'s merge (tools/run/merge.cpp, compiled in: the tools are one
# executable, not a library).
cefc_add_test(NAME run_merge_test
  SOURCES merge_test.cpp ${PROJECT_SOURCE_DIR}/tools/run/merge.cpp
  LIBS cefc_io cefc_core LABELS unit)
