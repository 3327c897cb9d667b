# What the tests that drive real processes share (issue 20): running a binary with its output
# captured, starting a server and waiting for it, scratch directories, read-only ledger queries,
# and the job specs they submit. Built once, linked by the daemon and client tests.
find_package(SQLite3 REQUIRED)
find_package(Boost 1.74 REQUIRED)
add_library(adh_test_support STATIC process.cpp scratch.cpp sqlite_query.cpp)
target_include_directories(adh_test_support PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(adh_test_support PUBLIC nlohmann_json::nlohmann_json PRIVATE adh_net SQLite::SQLite3)
adh_no_gcc12_restrict_false_positives(adh_test_support)  # the top-level CMakeLists.txt says why
