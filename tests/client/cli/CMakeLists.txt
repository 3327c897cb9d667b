# The built `adhpack` binary against a real `adhpackd serve` on loopback. Each test gets the two
# binaries' paths and waits for them to be built.
if(NOT (TARGET adhpack AND TARGET adhpackd))
  return()
endif()
find_package(Boost 1.74 REQUIRED)

# adh_cli_test(NAME SOURCE TIMEOUT [LIBS more...]): a client test with both binaries.
function(adh_cli_test name source timeout)
  adh_add_gtest(${name}
    SOURCES ${source}
    LIBS adh_test_support nlohmann_json::nlohmann_json adh_net ${ARGN}
    LABELS client
    TIMEOUT ${timeout})
  target_compile_definitions(${name} PRIVATE
    ADHPACKD_PATH="$<TARGET_FILE:adhpackd>" ADHPACK_PATH="$<TARGET_FILE:adhpack>"
    ADH_SOURCE_DIR="${CMAKE_SOURCE_DIR}" ADH_BINARY_DIR="${CMAKE_BINARY_DIR}")
  add_dependencies(${name} adhpackd adhpack)
endfunction()

# `util`: forkpty, for the tests that run the client on a terminal of its own.
adh_cli_test(client_cli_test cli_test.cpp 180 util)
# deploy/quickstart.sh on the binaries of this tree, beside a busy port (tens of seconds).
adh_cli_test(deploy_quickstart_test quickstart_test.cpp 600)
# Results exchange between two real daemons (export, import, refusals, adhpackd run --out).
adh_cli_test(client_exchange_test exchange_test.cpp 300 adh_bundle)
# https: the client and the daemon with a CA and certificate the test makes (openssl command).
adh_cli_test(client_tls_test tls_test.cpp 180)
# predict, suggest and the dry runs' predictions, on a daemon holding the soft campaign's bundle.
adh_cli_test(client_predict_test predict_cli_test.cpp 180)
