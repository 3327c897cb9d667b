# The test reads the file back through the HDF5 C API itself (adh_hdf5_for_tests), not only
# through read_h5md, and asks h5dump to parse it when h5dump is installed.
find_program(ADH_H5DUMP h5dump)
adh_add_gtest(adh_snapshot_tests SOURCES test_snapshot.cpp LIBS adh_snapshot adh_hdf5_for_tests adh_test_support LABELS unit)
target_compile_definitions(adh_snapshot_tests PRIVATE ADH_H5DUMP="${ADH_H5DUMP}")
