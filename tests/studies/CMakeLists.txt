# The linear models behind docs/stability.md (studies/delay_model.py) against
# hand-checked numbers; Debian's python3 with numpy (deploy/install-deps.sh).
add_test(NAME studies_delay_model
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/delay_model_test.py)
set_tests_properties(studies_delay_model PROPERTIES LABELS unit TIMEOUT 120)

# Every study file of studies/ loads and every run's scenario is valid (cefc study --check,
# which runs nothing): a study the docs cite cannot rot unnoticed.
file(GLOB CEFC_STUDY_FILES ${PROJECT_SOURCE_DIR}/studies/*.yaml)
foreach(study ${CEFC_STUDY_FILES})
  get_filename_component(name ${study} NAME_WE)
  add_test(NAME studies_check_${name} COMMAND $<TARGET_FILE:cefc> study ${study} --check)
  set_tests_properties(studies_check_${name} PROPERTIES LABELS unit TIMEOUT 120)
endforeach()
