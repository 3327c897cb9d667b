add_library(adh_scene STATIC simulation.cpp scene_params.cpp runner.cpp validation_scenes.cpp deposition.cpp
            estimate.cpp fidelity.cpp insertion.cpp)
target_include_directories(adh_scene PUBLIC ${CMAKE_SOURCE_DIR}/common)
target_link_libraries(adh_scene PUBLIC adh_contact adh_api nlohmann_json::nlohmann_json
                      PRIVATE adh_analysis adh_snapshot)
