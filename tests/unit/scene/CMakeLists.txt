# The scenes above the engine: what their preflight refuses before a job runs.
adh_add_gtest(unit_scene SOURCES preflight_test.cpp LIBS adh_scene LABELS unit)
