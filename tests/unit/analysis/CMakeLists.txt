adh_add_gtest(adh_analysis_tests
  SOURCES test_slab.cpp test_lattice.cpp test_coordination.cpp test_random_bed.cpp
  LIBS adh_analysis
  LABELS unit)
