adh_add_gtest(unit_api SOURCES job_spec_test.cpp LIBS adh_api LABELS unit)
