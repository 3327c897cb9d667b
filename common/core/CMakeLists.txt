add_library(adh_core STATIC neighbor_list.cpp)
target_include_directories(adh_core PUBLIC ${CMAKE_SOURCE_DIR}/common)
target_link_libraries(adh_core PUBLIC Eigen3::Eigen)
