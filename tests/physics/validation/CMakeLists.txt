adh_add_gtest(physics_validation
  SOURCES collision_test.cpp pull_off_test.cpp tangential_test.cpp engine_test.cpp extremes_test.cpp
  LIBS adh_scene adh_api LABELS physics TIMEOUT 600)
