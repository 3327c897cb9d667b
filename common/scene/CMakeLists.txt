# adh_engine: the DEM engine proper (Simulation: integrator, force loop, contact lifecycle, the
# inlet and the column of a deposition). It depends on core and contact only: no JSON, no schema,
# no HDF5, so a program can step spheres without the service (tests/physics/validation's
# physics_engine and the engine benchmark link nothing else).
add_library(adh_engine STATIC simulation.cpp simulation_state.cpp sleep.cpp insertion.cpp)
target_include_directories(adh_engine PUBLIC ${CMAKE_SOURCE_DIR}/common)
target_link_libraries(adh_engine PUBLIC adh_contact)

# adh_scene: the scenes a job spec names, read from JSON (scene_params), their preflight, cost
# estimate and runner, on top of the engine.
add_library(adh_scene STATIC scene_params.cpp runner.cpp validation_scenes.cpp deposition.cpp estimate.cpp fidelity.cpp
            regime.cpp measurability.cpp checkpoint.cpp)
target_include_directories(adh_scene PUBLIC ${CMAKE_SOURCE_DIR}/common)
target_link_libraries(adh_scene PUBLIC adh_engine adh_api nlohmann_json::nlohmann_json
                      PRIVATE adh_analysis adh_snapshot)
