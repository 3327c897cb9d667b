adh_add_gtest(unit_contact SOURCES jkr_test.cpp dmt_test.cpp lanes_test.cpp roles_test.cpp role_table_test.cpp LIBS adh_contact LABELS unit)
