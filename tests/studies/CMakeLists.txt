# The linear models behind docs/stability.md (studies/delay_model.py) against
# hand-checked numbers; Debian's python3 with numpy (deploy/install-deps.sh).
add_test(NAME studies_delay_model
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/delay_model_test.py)
set_tests_properties(studies_delay_model PROPERTIES LABELS unit TIMEOUT 120)
