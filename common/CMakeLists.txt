# Libraries shared by the daemon, the tests and the benchmarks, in dependency order:
# core <- contact <- scene <- analysis; eos stands alone; api uses only JSON (+ the schema);
# snapshot is the only module that includes HDF5.
foreach(module core contact eos api analysis snapshot scene)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
