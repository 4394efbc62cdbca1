# Tests of plant/'s DDS-free parts: the command guard.
cefc_add_test(NAME plant_command_guard_test SOURCES command_guard_test.cpp LIBS cefc_plant_guard LABELS unit)
