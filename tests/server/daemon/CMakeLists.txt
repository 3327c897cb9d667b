# Server tests: the handler without sockets, and the real daemon on a loopback port.
find_package(Boost 1.74 REQUIRED)

adh_add_gtest(server_handler_test
  SOURCES handler_test.cpp
  LIBS adh_server
  LABELS server)

adh_add_gtest(server_dashboard_test
  SOURCES dashboard_test.cpp
  LIBS adh_server adh_test_support
  LABELS server)

adh_add_gtest(server_daemon_test
  SOURCES daemon_test.cpp
  LIBS adh_eos adh_snapshot adh_test_support nlohmann_json::nlohmann_json Boost::headers
  LABELS server
  TIMEOUT 400)
target_compile_definitions(server_daemon_test PRIVATE ADHPACKD_PATH="$<TARGET_FILE:adhpackd>" ADH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(server_daemon_test adhpackd)

adh_add_gtest(server_forecast_test
  SOURCES forecast_test.cpp
  LIBS adh_server
  LABELS server)

adh_add_gtest(server_store_test
  SOURCES store_test.cpp
  LIBS adh_server adh_test_support
  LABELS server)

adh_add_gtest(server_config_test
  SOURCES config_test.cpp
  LIBS adh_server
  LABELS server)
target_compile_definitions(server_config_test PRIVATE ADH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

adh_add_gtest(server_admin_test
  SOURCES admin_test.cpp
  LIBS adh_test_support nlohmann_json::nlohmann_json Boost::headers
  LABELS server
  TIMEOUT 300)
target_compile_definitions(server_admin_test PRIVATE ADHPACKD_PATH="$<TARGET_FILE:adhpackd>")
add_dependencies(server_admin_test adhpackd)
# Named tokens, submitters and --read-token-required against the real daemon and `adhpackd token`.
adh_add_gtest(server_auth_test
  SOURCES auth_test.cpp
  LIBS adh_server adh_test_support Boost::headers
  LABELS server
  TIMEOUT 200)
target_compile_definitions(server_auth_test PRIVATE ADHPACKD_PATH="$<TARGET_FILE:adhpackd>")
add_dependencies(server_auth_test adhpackd)
# Imports from outside: deep records, the body read only after the token, one limit, streamed to disk.
adh_add_gtest(server_import_test
  SOURCES import_test.cpp
  LIBS adh_bundle adh_api adh_hdf5_for_tests adh_test_support nlohmann_json::nlohmann_json Boost::headers
  LABELS server
  TIMEOUT 200)
target_compile_definitions(server_import_test PRIVATE ADHPACKD_PATH="$<TARGET_FILE:adhpackd>")
add_dependencies(server_import_test adhpackd)
# HTTP/1.1 framing: transfer codings, HTTP/1.0 keep-alive, absolute-form, 100-continue, one Authorization.
adh_add_gtest(server_protocol_test
  SOURCES protocol_test.cpp
  LIBS adh_test_support nlohmann_json::nlohmann_json Boost::headers
  LABELS server
  TIMEOUT 120)
target_compile_definitions(server_protocol_test PRIVATE ADHPACKD_PATH="$<TARGET_FILE:adhpackd>")
add_dependencies(server_protocol_test adhpackd)
# A ledger damaged on disk: refused at start, or a named problem where stored text no longer parses.
adh_add_gtest(server_corruption_test
  SOURCES corruption_test.cpp
  LIBS adh_test_support nlohmann_json::nlohmann_json Boost::headers
  LABELS server
  TIMEOUT 120)
target_compile_definitions(server_corruption_test PRIVATE ADHPACKD_PATH="$<TARGET_FILE:adhpackd>")
add_dependencies(server_corruption_test adhpackd)
# Event streams: the cap under a race of openings, a revoked token's stream stopped.
adh_add_gtest(server_stream_test
  SOURCES stream_test.cpp
  LIBS adh_json adh_test_support nlohmann_json::nlohmann_json Boost::headers
  LABELS server
  TIMEOUT 120)
target_compile_definitions(server_stream_test PRIVATE ADHPACKD_PATH="$<TARGET_FILE:adhpackd>")
add_dependencies(server_stream_test adhpackd)
