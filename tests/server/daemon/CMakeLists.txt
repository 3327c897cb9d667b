# Server tests: the handler without sockets, and the real daemon on a loopback port.
find_package(Boost 1.74 REQUIRED)

# adh_daemon_test(NAME SOURCE TIMEOUT [LIBS...]): a test that starts the real adhpackd (its path
# compiled in as ADHPACKD_PATH, built first).
function(adh_daemon_test name source timeout)
  adh_add_gtest(${name}
    SOURCES ${source}
    LIBS adh_json adh_test_support nlohmann_json::nlohmann_json adh_net ${ARGN}
    LABELS server
    TIMEOUT ${timeout})
  target_compile_definitions(${name} PRIVATE ADHPACKD_PATH="$<TARGET_FILE:adhpackd>")
  add_dependencies(${name} adhpackd)
endfunction()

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
  LIBS adh_eos adh_snapshot adh_test_support nlohmann_json::nlohmann_json adh_net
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

adh_daemon_test(server_admin_test admin_test.cpp 300)
# Named tokens, submitters and --read-token-required against the real daemon and `adhpackd token`.
adh_daemon_test(server_auth_test auth_test.cpp 200 adh_server)
# Imports from outside: deep records, the body read only after the token, one limit, streamed to disk.
adh_daemon_test(server_import_test import_test.cpp 200 adh_bundle adh_api adh_hdf5_for_tests)
# HTTP/1.1 framing: transfer codings, HTTP/1.0 keep-alive, absolute-form, 100-continue, one Authorization.
adh_daemon_test(server_protocol_test protocol_test.cpp 120)
# A ledger damaged on disk: refused at start, or a named problem where stored text no longer parses.
adh_daemon_test(server_corruption_test corruption_test.cpp 120)
# Event streams: the cap under a race of openings, a revoked token's stream stopped.
adh_daemon_test(server_stream_test stream_test.cpp 120)
# The material map: predict, the dry run's prediction and suggest, on the campaign's own bundle.
adh_daemon_test(server_predict_test predict_test.cpp 200 adh_bundle)
target_compile_definitions(server_predict_test PRIVATE ADH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# Signed bundles: adhpackd key, run --out --data, trusted / untrusted imports, bad and hostile signatures.
adh_daemon_test(server_signing_test signing_test.cpp 200 adh_bundle)
# GET /v1/points: the depositions grouped by (r_p, w, Ad) in columns, its filters and its 400s.
adh_daemon_test(server_points_test points_test.cpp 120 adh_server)

# Restart files with real processes: `adhpackd run --checkpoint/--resume` killed and resumed, and a
# daemon killed mid-job whose successor resumes it. Seconds of simulation each: label `integration`,
# outside the sanitizer tree's labels (ADH_SANITIZED_LABELS), where it would take minutes.
adh_add_gtest(server_resume_test
  SOURCES resume_test.cpp
  LIBS adh_server adh_json adh_test_support nlohmann_json::nlohmann_json adh_net adh_snapshot
  LABELS integration
  TIMEOUT 180)
target_compile_definitions(server_resume_test PRIVATE ADHPACKD_PATH="$<TARGET_FILE:adhpackd>")
add_dependencies(server_resume_test adhpackd)
