# The one reader of JSON that comes from outside the process: request bodies, bundle records and
# manifests, config files, job-spec files, the Slurm executor's spool files. nlohmann only, so
# every module (the client's bundle code too) can link it.
add_library(adh_json STATIC strict_json.cpp)
target_include_directories(adh_json PUBLIC ${CMAKE_SOURCE_DIR}/common)
target_link_libraries(adh_json PUBLIC nlohmann_json::nlohmann_json)
adh_no_gcc12_restrict_false_positives(adh_json)  # top-level CMakeLists.txt says why
