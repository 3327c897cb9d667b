# Curve evaluation time of the equation of state (built, never run by ctest).
add_executable(eos_bench eos_bench.cpp)
target_link_libraries(eos_bench PRIVATE adh_eos benchmark::benchmark)
