# The scenes above the engine: what their preflight refuses before a job runs.
adh_add_gtest(unit_scene SOURCES preflight_test.cpp thread_count_test.cpp LIBS adh_scene LABELS unit)
adh_add_gtest(unit_stop_rule SOURCES stop_rule_test.cpp LIBS adh_scene LABELS unit)
adh_add_gtest(unit_live_eta SOURCES live_eta_test.cpp LIBS adh_scene adh_api LABELS unit)
