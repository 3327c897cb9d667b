# HTTP load benchmark of the daemon (built, never run by ctest): results_load.sh seeds a ledger
# with adh_bench_seed_results, starts adhpackd serve with jobs running, and drives it with wrk.
add_executable(adh_bench_seed_results seed_results.cpp)
target_link_libraries(adh_bench_seed_results PRIVATE adh_server)
configure_file(results_load.sh ${CMAKE_CURRENT_BINARY_DIR}/results_load.sh COPYONLY)
# Import at scale: N records into a fresh ledger while submissions keep coming (issue 37 item 4).
add_executable(adh_bench_import import_bench.cpp)
target_link_libraries(adh_bench_import PRIVATE adh_server)
