# physics_engine links the engine alone (no JSON, no schema): the tangential roles through driven
# pairs. Its four tests take 10-20 ms each, so the sanitizer run has them too (label sanitize).
adh_add_gtest(physics_engine SOURCES tangential_test.cpp LIBS adh_engine LABELS physics sanitize TIMEOUT 600)
adh_add_gtest(physics_validation
  SOURCES collision_test.cpp pull_off_test.cpp engine_test.cpp extremes_test.cpp adaptive_step_test.cpp
          estimate_campaign_test.cpp sleep_test.cpp dmt_test.cpp
  LIBS adh_scene adh_api LABELS physics TIMEOUT 600)
# The cost estimate is checked against the campaign's stored runs (docs/data/reproduction).
target_compile_definitions(physics_validation PRIVATE ADH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# The reproduction report's verdict rules on made-up runs whose answer is known (python3 is a CI
# dependency: the Slurm test and the campaign scripts use it).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME reproduction_report_rules
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/report_rules_test.py)
  set_tests_properties(reproduction_report_rules PROPERTIES LABELS physics TIMEOUT 60)
endif()
