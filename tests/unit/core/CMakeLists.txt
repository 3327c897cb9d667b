adh_add_gtest(unit_core SOURCES particles_test.cpp LIBS adh_core LABELS unit)
