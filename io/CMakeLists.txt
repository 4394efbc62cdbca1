# cefc_io: the edge where files meet the plain structs of core/: the one scenario
# loader (YAML -> core::Scenario, --set overrides) and the one results writer
# (trajectory.csv, summary.json, report.md, run.mcap, report.html, figures via the
# caller's plotting script).
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.2 REQUIRED)
find_package(ZLIB REQUIRED)   # CRC-32 of MCAP records
find_package(zstd REQUIRED)   # MCAP chunk compression
find_package(OpenSSL 3 REQUIRED)  # SHA-256 of the scenario's method (method_hash.cpp)

add_library(cefc_io scenario_load.cpp scenario_echo.cpp scenario_yaml_util.cpp scenario_doc.cpp trajectory_csv.cpp
            results.cpp results_dir.cpp run_events.cpp network_summary.cpp law_text.cpp
            mcap_writer.cpp foxglove_schemas.cpp run_mcap.cpp report_html.cpp report_html_page.cpp
            method_hash.cpp incarnations.cpp)
target_include_directories(cefc_io PUBLIC ${PROJECT_SOURCE_DIR})
# nlohmann::json is part of the results API (the caller's free-form "extra" object).
target_link_libraries(cefc_io PUBLIC cefc_core cefc_netem nlohmann_json::nlohmann_json
                      PRIVATE yaml-cpp OpenSSL::Crypto cefc_runtime cefc_options ZLIB::ZLIB zstd::libzstd_shared)
