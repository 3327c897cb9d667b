# adh_gp: Gaussian-process regression on Eigen alone (gp.hpp). adh_predict: the lab's material map
# over stored (spec, result) pairs (material_map.hpp), on the scene layer for a spec's coordinates.
add_library(adh_gp STATIC gp.cpp)
target_include_directories(adh_gp PUBLIC ${CMAKE_SOURCE_DIR}/common)
target_link_libraries(adh_gp PUBLIC Eigen3::Eigen)
target_compile_features(adh_gp PUBLIC cxx_std_20)

add_library(adh_predict STATIC material_map.cpp)
target_link_libraries(adh_predict PUBLIC adh_gp adh_scene nlohmann_json::nlohmann_json)
# GCC 12 warns inside Eigen's AVX-512 GEMM packing (a vector "may be used uninitialized" that the
# intrinsic overwrites whole): a known false positive of that compiler, not of this code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(adh_gp PRIVATE -Wno-maybe-uninitialized)
  target_compile_options(adh_predict PRIVATE -Wno-maybe-uninitialized)
endif()
