adh_add_gtest(physics_deposition SOURCES deposition_test.cpp extremes_test.cpp inlet_test.cpp default_preset_test.cpp validity_test.cpp live_eta_test.cpp restart_test.cpp LIBS adh_scene adh_api adh_snapshot LABELS physics TIMEOUT 900)
target_compile_definitions(physics_deposition PRIVATE ADH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
