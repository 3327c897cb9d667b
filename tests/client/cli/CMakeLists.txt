# The built `adhpack` binary against a real `adhpackd serve` on loopback.
if(TARGET adhpack AND TARGET adhpackd)
  find_package(Boost 1.74 REQUIRED)
  adh_add_gtest(client_cli_test
    SOURCES cli_test.cpp
    LIBS nlohmann_json::nlohmann_json Boost::headers
    LABELS client
    TIMEOUT 180)
  target_compile_definitions(client_cli_test PRIVATE
    ADHPACKD_PATH="$<TARGET_FILE:adhpackd>" ADHPACK_PATH="$<TARGET_FILE:adhpack>" BOOST_ASIO_NO_DEPRECATED
    ADH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(client_cli_test adhpackd adhpack)
endif()

# https: the client and the daemon with a CA and certificate the test makes (openssl command).
if(TARGET adhpack AND TARGET adhpackd)
  adh_add_gtest(client_tls_test
    SOURCES tls_test.cpp
    LIBS nlohmann_json::nlohmann_json Boost::headers
    LABELS client
    TIMEOUT 180)
  target_compile_definitions(client_tls_test PRIVATE
    ADHPACKD_PATH="$<TARGET_FILE:adhpackd>" ADHPACK_PATH="$<TARGET_FILE:adhpack>" BOOST_ASIO_NO_DEPRECATED)
  add_dependencies(client_tls_test adhpackd adhpack)
endif()
