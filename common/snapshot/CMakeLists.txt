# H5MD 1.1 snapshots (docs/analysis.md, Snapshots). The only module that includes HDF5; hdf5.h stays in
# the .cpp files and h5.hpp (private to this folder), never in snapshot.hpp.
# FindHDF5's C component test-compiles a C file, and the project enables only CXX.
enable_language(C)
find_package(HDF5 REQUIRED COMPONENTS C)

add_library(adh_snapshot STATIC h5.cpp write.cpp read.cpp checkpoint.cpp)
target_include_directories(adh_snapshot PUBLIC ${CMAKE_SOURCE_DIR}/common)
target_include_directories(adh_snapshot SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(adh_snapshot PRIVATE ${HDF5_DEFINITIONS})
target_link_libraries(adh_snapshot PUBLIC Eigen3::Eigen PRIVATE ${HDF5_C_LIBRARIES})

# For tests that inspect a snapshot with the raw HDF5 C API, independently of read_h5md.
add_library(adh_hdf5_for_tests INTERFACE)
target_include_directories(adh_hdf5_for_tests SYSTEM INTERFACE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(adh_hdf5_for_tests INTERFACE ${HDF5_DEFINITIONS})
target_link_libraries(adh_hdf5_for_tests INTERFACE ${HDF5_C_LIBRARIES})
