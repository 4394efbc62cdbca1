# cefc: the user front end. main.cpp registers one subcommand per cmd_<name>.cpp.
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)

# The study runner (cefc study), a library so its tests need not link the front end.
add_library(cefc_study study.cpp study_spec.cpp study_csv.cpp study_schema.cpp study_report.cpp study_shard.cpp)
target_link_libraries(cefc_study PUBLIC cefc_io cefc_sim cefc_runtime PRIVATE yaml-cpp cefc_options)

# The run pipeline's collect and report stages (tools/run/: records, merge, collect,
# report), a library so their tests need not start a process or link the front end.
add_library(cefc_run_collect run/records.cpp run/merge.cpp run/process_counters.cpp run/collect.cpp
  run/launch_record.cpp run/report.cpp)
target_link_libraries(cefc_run_collect PUBLIC cefc_io cefc_core cefc_runtime PRIVATE cefc_options)
# Its plan and launch stages (plan, launch, launcher, packet router, options).
add_library(cefc_run_launch run/plan.cpp run/launch.cpp run/launcher.cpp run/packet_net.cpp run/run_options.cpp
  secure_run.cpp)
target_link_libraries(cefc_run_launch PUBLIC cefc_run_collect cefc_io cefc_idl cefc_security cefc_runtime
  CLI11::CLI11 PRIVATE cefc_options)

add_executable(cefc main.cpp cmd_study.cpp cmd_sim.cpp cmd_run.cpp cmd_collect.cpp cmd_wait_ready.cpp
  cmd_reproduce.cpp reproduce.cpp delay_table.cpp loss_table.cpp scripts.cpp cmd_keys.cpp)
target_link_libraries(cefc PRIVATE cefc_run_launch cefc_run_collect cefc_study cefc_io cefc_sim cefc_idl
  cefc_daemon cefc_security cefc_runtime cefc_cli CLI11::CLI11 cefc_options)

# cefc-dds-config: the one Cyclone config generator (dds/config.hpp) for deploy scripts;
# here, not in dds/, because --keystore needs the keystore layout (security/, above dds/).
add_executable(cefc-dds-config dds_config_main.cpp)
target_link_libraries(cefc-dds-config PRIVATE cefc_dds cefc_security cefc_runtime cefc_cli cefc_options)
# The plotting scripts' fallback location (tools/scripts.hpp): this source tree. An
# installed cefc finds them in ../share/cefc/scripts beside its bin/ (cmake/install.cmake).
set_source_files_properties(scripts.cpp PROPERTIES COMPILE_DEFINITIONS
  "CEFC_TOOLS_SOURCE_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}\";CEFC_PY_PATH=\"${CEFC_PY}\"")
