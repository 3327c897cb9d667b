add_library(adh_contact STATIC material.cpp normal_jkr.cpp model.cpp)
target_include_directories(adh_contact PUBLIC ${CMAKE_SOURCE_DIR}/common)
target_link_libraries(adh_contact PUBLIC adh_core)
