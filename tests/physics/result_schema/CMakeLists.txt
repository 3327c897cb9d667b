# The result contract (schemas/v1/result.schema.json): every scene's real output, run by the engine
# here, validates against it, and a result with an unknown member or a wrong type does not. The
# runs are small (two-sphere scenes, depositions of 10-60 spheres at draft, ten at once on threads):
# 15 s together on the shared two-core machine when written.
adh_add_gtest(physics_result_schema SOURCES result_schema_test.cpp LIBS adh_scene adh_api LABELS physics TIMEOUT 300)
target_compile_definitions(physics_result_schema PRIVATE ADH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
