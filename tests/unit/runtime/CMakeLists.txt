# Tests of runtime/: latency statistics, scheduling.
cefc_add_test(NAME runtime_test SOURCES runtime_test.cpp LIBS cefc_runtime Threads::Threads LABELS unit)
cefc_add_test(NAME runtime_latency_histogram_test SOURCES latency_histogram_test.cpp LIBS cefc_runtime LABELS unit)
cefc_add_test(NAME runtime_supervisor_test SOURCES supervisor_test.cpp LIBS cefc_runtime LABELS unit)
