# Libraries shared by the daemon, the tests and the benchmarks. Dependencies point one way:
# core <- contact <- engine (scene/: Simulation) <- scene (the JSON scenes), which also uses api
# (JSON + the schema), analysis (voro++) and snapshot (the only module that includes HDF5);
# eos stands alone.
set(ADH_SKIP_MODULES "" CACHE STRING "Modules to leave out (developer builds of a partial tree)")
foreach(module core contact eos api analysis snapshot scene)
  if(NOT module IN_LIST ADH_SKIP_MODULES AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
