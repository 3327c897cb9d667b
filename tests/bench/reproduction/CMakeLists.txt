# Built, never run by ctest: the reproduction campaign (campaign.py) and its report (report.py),
# which reads snapshots through this tool.
add_executable(adh_snapshot_json snapshot_json.cpp)
target_link_libraries(adh_snapshot_json PRIVATE adh_snapshot nlohmann_json::nlohmann_json)
target_include_directories(adh_snapshot_json PRIVATE ${CMAKE_SOURCE_DIR}/common)
add_executable(adh_eos_report eos_report.cpp)
target_link_libraries(adh_eos_report PRIVATE adh_eos nlohmann_json::nlohmann_json)
target_include_directories(adh_eos_report PRIVATE ${CMAKE_SOURCE_DIR}/common)
