# Unit tests of cefc_netem: parser, tables, statistical properties of the link model
# (large seeded samples against confidence intervals computed in the test), network
# config and delivery queue.
foreach(t spec dist_tables link_model network)
  cefc_add_test(NAME cefc_netem_${t}_test SOURCES ${t}_test.cpp LIBS cefc_netem LABELS unit)
endforeach()
