adh_add_gtest(eos_branch_test SOURCES branch_test.cpp LIBS adh_eos LABELS eos)
adh_add_gtest(eos_fit_test SOURCES fit_test.cpp LIBS adh_eos LABELS eos)
