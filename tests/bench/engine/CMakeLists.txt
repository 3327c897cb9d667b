add_executable(adh_bench_engine engine_bench.cpp)
target_link_libraries(adh_bench_engine PRIVATE adh_engine benchmark::benchmark)  # the engine alone
