find_package(benchmark REQUIRED)
if(TARGET cefc_sim)
  add_executable(cefc_bench_sim sim_bench.cpp)
  target_link_libraries(cefc_bench_sim PRIVATE cefc_sim benchmark::benchmark cefc_options)
  # The bare-loop baseline gets the options of the simulator's kernel
  # (sim/CMakeLists.txt), so that it vectorises the same way (and, like it, no TSan for
  # its target_clones).
  set(_bench_options -fno-math-errno -fno-trapping-math ${CEFC_UNSANITIZED_OPTIONS})
  set_source_files_properties(sim_bench.cpp PROPERTIES COMPILE_OPTIONS "${_bench_options}")
endif()
