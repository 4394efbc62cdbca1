# A run's views: run.mcap read by the MCAP project's TypeScript readers
# (tools/js/check_mcap.mjs: @mcap/core, @foxglove/schemas from npm, installed into
# tools/js by deploy/install-deps.sh) for `cefc sim` and a lockstep `cefc run`, and
# report.html rendered by headless Chromium (Debian's chromium); a study's report and
# figures for every shape.
if(TARGET cefc)
  add_test(NAME views.mcap_sim
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mcap_test.sh sim $<TARGET_FILE:cefc> ${PROJECT_SOURCE_DIR})
  add_test(NAME views.mcap_lockstep
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mcap_test.sh lockstep $<TARGET_FILE:cefc> ${PROJECT_SOURCE_DIR})
  add_test(NAME views.mcap_realtime
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mcap_test.sh realtime $<TARGET_FILE:cefc> ${PROJECT_SOURCE_DIR})
  set_tests_properties(views.mcap_lockstep views.mcap_realtime PROPERTIES
                       REQUIRED_FILES "$<TARGET_FILE:cefc-agent>;$<TARGET_FILE:cefc-plant>")
  add_test(NAME views.report_html
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report_html_test.py $<TARGET_FILE:cefc>
                   ${PROJECT_SOURCE_DIR}/scenarios/paper.yaml ${CMAKE_CURRENT_BINARY_DIR}/report_html)
  # cefc study for no axis, one axis (a delay sweep; with and without figures), two and
  # three axes: report.md and the figures of each shape.
  add_test(NAME views.study_shapes
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/study_shapes_test.py $<TARGET_FILE:cefc>
                   ${CMAKE_CURRENT_BINARY_DIR}/study_shapes)
  # plot_run.py's figures: no q for the tail, V's log floor, the reference on top, math
  # labels, the final path named.
  add_test(NAME views.plot_run
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_run_test.py $<TARGET_FILE:cefc> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/plot_run)
  set_tests_properties(views.mcap_sim views.mcap_lockstep views.mcap_realtime views.report_html views.study_shapes
                       views.plot_run PROPERTIES
                       LABELS "unit;views" TIMEOUT 240)
endif()
