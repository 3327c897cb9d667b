# Libraries shared by the daemon, the tests and the benchmarks. Dependencies point one way:
#   adh_core (Eigen) <- adh_contact <- adh_engine (scene/simulation, scene/insertion: the DEM
#   engine, Eigen alone; tests/physics/engine_alone checks it) <- adh_scene (the JSON scenes)
# adh_scene links adh_api (nlohmann JSON, the schema through valijson, OpenSSL for the spec hash)
# publicly, and adh_analysis (voro++) and adh_snapshot (the only module that includes HDF5)
# privately. adh_eos stands alone (standard library only); so does adh_bundle (the results-exchange
# format: JSON + OpenSSL's SHA-256, through the header-only api/sha256.hpp that the spec hash and
# the server's token hashes use too), for the client and the daemon. No module here links the server.
set(ADH_SKIP_MODULES "" CACHE STRING "Modules to leave out (developer builds of a partial tree)")
foreach(module core contact eos json api analysis snapshot scene bundle predict)
  if(NOT module IN_LIST ADH_SKIP_MODULES AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
