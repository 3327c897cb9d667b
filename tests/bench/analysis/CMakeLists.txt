# Built, never run by ctest: ./build/tests/bench/analysis/adh_bench_analysis
add_executable(adh_bench_analysis bench_packing.cpp)
target_link_libraries(adh_bench_analysis PRIVATE adh_analysis benchmark::benchmark benchmark::benchmark_main)
target_include_directories(adh_bench_analysis PRIVATE ${CMAKE_SOURCE_DIR})
