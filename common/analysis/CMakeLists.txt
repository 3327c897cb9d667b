# Packing measurements of docs/physics.md (5): slab φ, Voronoi φ, coordination, P(c).
# voro++ (Debian voro++-dev 0.4.6) ships no CMake config, so it is located by hand and
# linked PRIVATE: it stays behind analysis/voronoi.hpp and never reaches a public header.
find_path(VORO_INCLUDE_DIR voro++/voro++.hh REQUIRED)
find_library(VORO_LIBRARY NAMES voro++ REQUIRED)

add_library(adh_analysis STATIC
  slab.cpp
  coordination.cpp
  voronoi.cpp
  packing.cpp)
target_include_directories(adh_analysis PUBLIC ${CMAKE_SOURCE_DIR}/common)
target_include_directories(adh_analysis SYSTEM PRIVATE ${VORO_INCLUDE_DIR})
target_link_libraries(adh_analysis PUBLIC Eigen3::Eigen PRIVATE ${VORO_LIBRARY})
