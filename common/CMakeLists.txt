# Libraries shared by the daemon, the tests and the benchmarks, in dependency order:
# core <- contact <- scene <- analysis; eos stands alone; api uses only JSON (+ the schema);
# snapshot is the only module that includes HDF5.
set(ADH_SKIP_MODULES "" CACHE STRING "Modules to leave out (developer builds of a partial tree)")
foreach(module core contact eos api analysis snapshot scene)
  if(NOT module IN_LIST ADH_SKIP_MODULES AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
