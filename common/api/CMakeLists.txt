find_package(valijson CONFIG REQUIRED)
find_package(OpenSSL REQUIRED)

# The schema is the API contract; it is compiled into the binaries so a job spec is validated
# the same way whether it arrives over HTTP or on the command line. schema.cpp is the one place
# valijson is used (the daemon's request schemas validate through it too); it stays PRIVATE.
file(READ ${CMAKE_SOURCE_DIR}/schemas/v1/job_spec.schema.json ADH_JOB_SPEC_SCHEMA)
configure_file(schema_text.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/schema_text.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/schemas/v1/job_spec.schema.json)

add_library(adh_api STATIC job_spec.cpp schema.cpp ${CMAKE_CURRENT_BINARY_DIR}/schema_text.cpp)
target_include_directories(adh_api PUBLIC ${CMAKE_SOURCE_DIR}/common)
target_link_libraries(adh_api PUBLIC adh_json nlohmann_json::nlohmann_json PRIVATE valijson OpenSSL::Crypto)
target_compile_definitions(adh_api PRIVATE ADH_CODE_VERSION="${ADH_CODE_VERSION}")
adh_no_gcc12_restrict_false_positives(adh_api)  # top-level CMakeLists.txt says why
