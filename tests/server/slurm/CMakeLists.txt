# The Slurm executor: its pure parts without a cluster (gtest), and the daemon against a real
# single-node Slurm that tests/support/slurm_cluster.sh starts (skips, status 77, where it cannot).
adh_add_gtest(server_slurm_unit_test
  SOURCES slurm_unit_test.cpp
  LIBS adh_server
  LABELS server)
target_compile_definitions(server_slurm_unit_test PRIVATE ADHPACKD_PATH="$<TARGET_FILE:adhpackd>"
                                                          ADH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(server_slurm_unit_test adhpackd)

find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  message(WARNING "python3 not found: the slurm_executor test is not registered")
  return()
endif()
add_test(NAME slurm_executor
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/slurm_executor_test.py
                 --adhpackd $<TARGET_FILE:adhpackd> --cluster ${CMAKE_SOURCE_DIR}/tests/support/slurm_cluster.sh)
# It starts slurmctld/slurmd and runs 5 depositions on every core: alone, so the timing is sane.
set_tests_properties(slurm_executor PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 420 LABELS "server;slurm" RUN_SERIAL TRUE)
