cefc_add_test(NAME cefc_sim_test SOURCES closed_loop_test.cpp semantics_test.cpp
              fast_path_test.cpp long_chain_test.cpp fallback_test.cpp delay_test.cpp exchange_mode_test.cpp LIBS cefc_sim LABELS "unit;sim")
