# The code's own rules: no function outside tests/ and bench/ over 100 lines (the
# parameter table is data and exempt).
add_test(NAME style.function_length
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/function_length_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(style.function_length PROPERTIES LABELS unit TIMEOUT 60)
add_test(NAME style.function_length_self_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/function_length_test.py --self-test)
set_tests_properties(style.function_length_self_test PROPERTIES LABELS unit TIMEOUT 60)
