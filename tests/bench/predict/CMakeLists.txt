# The material map's coverage, learning curve and cost on docs/data/reproduction (built, never run by ctest).
add_executable(predict_bench predict_bench.cpp)
target_link_libraries(predict_bench PRIVATE adh_predict adh_json)
target_include_directories(predict_bench PRIVATE ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/common)
target_compile_definitions(predict_bench PRIVATE ADH_REPRODUCTION_DIR="${CMAKE_SOURCE_DIR}/docs/data/reproduction")
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(predict_bench PRIVATE -Wno-maybe-uninitialized)
endif()
