find_package(ZLIB REQUIRED)  # views_test recomputes the MCAP CRCs
cefc_add_test(NAME cefc_io_test
  SOURCES scenario_io_test.cpp trajectory_csv_test.cpp results_test.cpp results_dir_test.cpp views_test.cpp method_hash_test.cpp incarnations_test.cpp
  LIBS cefc_io ZLIB::ZLIB)
target_compile_definitions(cefc_io_test PRIVATE
  CEFC_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios" CEFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CEFC_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/tools/plot_run.py" CEFC_PY_PATH="${CEFC_PY}")
