# physics_engine links the engine alone (no JSON, no schema): the tangential roles through driven pairs.
adh_add_gtest(physics_engine SOURCES tangential_test.cpp LIBS adh_engine LABELS physics TIMEOUT 600)
adh_add_gtest(physics_validation
  SOURCES collision_test.cpp pull_off_test.cpp engine_test.cpp extremes_test.cpp adaptive_step_test.cpp
          estimate_campaign_test.cpp
  LIBS adh_scene adh_api LABELS physics TIMEOUT 600)
# The cost estimate is checked against the campaign's stored runs (docs/data/reproduction).
target_compile_definitions(physics_validation PRIVATE ADH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
