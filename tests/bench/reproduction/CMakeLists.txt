# Tools of the reproduction campaign (campaign.py) and its report (report.py): snapshots read through
# adh_snapshot_json, the EOS side through adh_eos_report, the map's smooth fit through adh_map_gp.
add_executable(adh_snapshot_json snapshot_json.cpp)
target_link_libraries(adh_snapshot_json PRIVATE adh_snapshot nlohmann_json::nlohmann_json)
target_include_directories(adh_snapshot_json PRIVATE ${CMAKE_SOURCE_DIR}/common)
add_executable(adh_eos_report eos_report.cpp)
target_link_libraries(adh_eos_report PRIVATE adh_eos nlohmann_json::nlohmann_json)
target_include_directories(adh_eos_report PRIVATE ${CMAKE_SOURCE_DIR}/common)
add_executable(adh_map_gp map_gp.cpp)
target_link_libraries(adh_map_gp PRIVATE adh_gp nlohmann_json::nlohmann_json)
# The map's smooth fit on made-up runs whose answer is known (seconds; python3 is a CI dependency).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME reproduction_map_gp
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/map_gp_test.py $<TARGET_FILE:adh_map_gp>)
  set_tests_properties(reproduction_map_gp PROPERTIES LABELS physics TIMEOUT 120)
endif()
