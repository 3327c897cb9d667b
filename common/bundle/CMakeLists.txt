# The results-exchange bundle (adhpack export / import, adhpackd run --out): a directory with a
# manifest of SHA-256 checksums, optionally signed (Ed25519, signature.cpp). JSON (read through
# adh_json's depth limit) and OpenSSL's libcrypto only, so the client can link it.
find_package(OpenSSL REQUIRED)
add_library(adh_bundle STATIC bundle.cpp signature.cpp)
target_include_directories(adh_bundle PUBLIC ${CMAKE_SOURCE_DIR}/common)
target_link_libraries(adh_bundle PUBLIC nlohmann_json::nlohmann_json PRIVATE adh_json OpenSSL::Crypto)
adh_no_gcc12_restrict_false_positives(adh_bundle)  # top-level CMakeLists.txt says why
